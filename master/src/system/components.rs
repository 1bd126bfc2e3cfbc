//! The checks of a system's components: the SSD's `<Elements>` (FMU components only, unique
//! names), each component's source (inside the package), its FMU (opened with the single-FMU
//! checks) and its connectors (each names a variable of the FMU with the causality of its kind
//! and, if declared, its type), and the FMI functions the run will call.

use std::path::{Path, PathBuf};

use crate::archive;
use crate::calls::accessor_name;
use crate::error::MasterError;
use crate::fmu::{FmiVersion, Fmu};
use crate::ssd::{ComponentElement, ElementItem, SystemElement};
use crate::system::error::ssd_error;
use crate::system::structure::{Component, Connector, ConnectorKind};
use crate::variable::{VarType, Variable};

/// The system's components as written, checked before any FMU is opened: no nested systems
/// or signal dictionaries, at least one component, unique names, FMU components only.
pub(crate) fn component_elements<'a>(
    path: &Path,
    system: &'a SystemElement,
) -> Result<Vec<&'a ComponentElement>, MasterError> {
    let mut elements = Vec::new();
    for item in system.elements.iter().flat_map(|e| &e.items) {
        match item {
            ElementItem::Component(c) => elements.push(c),
            ElementItem::System(_) => {
                return Err(ssd_error(
                    path,
                    format!(
                        "system \"{}\" contains a nested <System>: nested systems are not \
                         supported",
                        system.name
                    ),
                ))
            }
            ElementItem::SignalDictionaryReference(_) => {
                return Err(ssd_error(
                    path,
                    "signal dictionary references are not supported",
                ))
            }
            ElementItem::Other => {}
        }
    }
    if elements.is_empty() {
        return Err(ssd_error(
            path,
            format!("system \"{}\" has no components", system.name),
        ));
    }
    for (i, c) in elements.iter().enumerate() {
        if elements[..i].iter().any(|d| d.name == c.name) {
            return Err(ssd_error(
                path,
                format!("two components are named \"{}\"", c.name),
            ));
        }
        if let Some(t) = &c.component_type {
            if t != "application/x-fmu-sharedlibrary" {
                return Err(ssd_error(
                    path,
                    format!(
                        "component \"{}\" has type \"{t}\": only FMUs \
                         (application/x-fmu-sharedlibrary) are supported",
                        c.name
                    ),
                ));
            }
        }
    }
    Ok(elements)
}

/// Opens each component's FMU (extracted, checked; not instantiated) and binds its
/// connectors; `base` is the folder the sources are relative to. All the FMUs unpack within
/// one budget, `limits` (a package naming one bomb FMU in a thousand components gets no
/// thousand budgets).
pub(crate) fn open_components(
    path: &Path,
    base: &Path,
    elements: &[&ComponentElement],
    mut limits: archive::Limits,
) -> Result<Vec<Component>, MasterError> {
    let mut components = Vec::new();
    for c in elements {
        let source = resolve_source(path, base, &c.source, &c.name)?;
        // Co-Simulation when the FMU has it, else Model Exchange (integrated by the master).
        let (fmu, unpacked) = Fmu::open_within_as(&source, limits, None)?;
        limits = limits.after(unpacked);
        let connectors = bind_connectors(path, c, &fmu)?;
        components.push(Component {
            name: c.name.clone(),
            source: c.source.clone(),
            fmu,
            connectors,
            parameters: Vec::new(),
        });
    }
    Ok(components)
}

/// The component's declared connectors, each bound to the FMU variable of its name.
fn bind_connectors(
    path: &Path,
    c: &ComponentElement,
    fmu: &Fmu,
) -> Result<Vec<Connector>, MasterError> {
    let mut connectors: Vec<Connector> = Vec::new();
    for k in c.connectors.iter().flat_map(|k| &k.connectors) {
        let here = format!("component \"{}\", connector \"{}\"", c.name, k.name);
        if connectors.iter().any(|o| o.name == k.name) {
            return Err(ssd_error(path, format!("{here}: declared twice")));
        }
        let kind = ConnectorKind::parse(&k.kind).ok_or_else(|| {
            ssd_error(
                path,
                format!(
                    "{here}: kind \"{}\" is not supported for an FMU connector; expected \
                     input, output, parameter or calculatedParameter",
                    k.kind
                ),
            )
        })?;
        let (index, var) = fmu
            .variables
            .iter()
            .enumerate()
            .find(|(_, v)| v.name == k.name)
            .ok_or_else(|| {
                ssd_error(
                    path,
                    format!(
                        "{here}: {} ({}) has no variable \"{}\"",
                        c.source, fmu.model_name, k.name
                    ),
                )
            })?;
        if var.causality != kind.causality() {
            return Err(ssd_error(
                path,
                format!(
                    "{here}: the connector is of kind \"{}\" but variable \"{}\" of {} \
                     has causality \"{}\"",
                    kind.name(),
                    var.name,
                    c.source,
                    var.causality
                ),
            ));
        }
        match k.declared_type() {
            Err(unsupported) => return Err(ssd_error(path, format!("{here}: {unsupported}"))),
            Ok(Some(t)) if !t.same_as(var.ty) => {
                return Err(ssd_error(
                    path,
                    format!(
                        "{here}: the connector is declared {} but variable \"{}\" of {} \
                         is {}",
                        t.name(),
                        var.name,
                        c.source,
                        var.type_name()
                    ),
                ))
            }
            _ => {}
        }
        if var.ty == VarType::String && kind != ConnectorKind::Parameter {
            return Err(ssd_error(
                path,
                format!("{here}: {} connectors are not supported", var.type_name()),
            ));
        }
        if var.is_array() && kind != ConnectorKind::Parameter {
            return Err(ssd_error(
                path,
                format!(
                    "{here}: variable \"{}\" is an array ({} elements): array connectors are \
                     not supported (connect scalars)",
                    var.name,
                    var.count()
                ),
            ));
        }
        connectors.push(Connector {
            name: k.name.clone(),
            kind,
            variable: index,
            ty: var.ty,
        });
    }
    Ok(connectors)
}

/// A component's `source`, relative to the SSD's folder (a `file:` URI prefix is accepted).
fn resolve_source(
    path: &Path,
    base: &Path,
    source: &str,
    component: &str,
) -> Result<PathBuf, MasterError> {
    let rel = source.strip_prefix("file:").unwrap_or(source);
    if rel.contains("://") {
        return Err(ssd_error(
            path,
            format!(
                "component \"{component}\": source \"{source}\" is not a relative path; only \
                 sources inside the package are supported"
            ),
        ));
    }
    let resolved = base.join(rel);
    // A package's components are its own files: a source that climbs out of the extracted
    // archive (`../..`) or is absolute would load whatever lies there. (An `.ssd` next to its
    // files is a folder the user laid out, and may point beside it.)
    let archive = path.extension().is_some_and(|e| e == "ssp");
    if archive {
        let inside = match (resolved.canonicalize(), base.canonicalize()) {
            (Ok(file), Ok(root)) => file.starts_with(&root),
            _ => !Path::new(rel).is_absolute() && !rel.split(['/', '\\']).any(|part| part == ".."),
        };
        if !inside {
            return Err(ssd_error(
                path,
                format!(
                    "component \"{component}\": source \"{source}\" lies outside the package; \
                     only sources inside the package are supported"
                ),
            ));
        }
    }
    if !resolved.is_file() {
        return Err(ssd_error(
            path,
            format!(
                "component \"{component}\": source \"{source}\" does not exist{}",
                if path.extension().is_some_and(|e| e == "ssd") {
                    format!(" (next to {})", path.display())
                } else {
                    " in the archive".to_string()
                }
            ),
        ));
    }
    Ok(resolved)
}

/// Each binary must export what the run calls: its terminate function, the setters of its
/// inputs and parameters, the getters of its outputs.
pub(crate) fn require_functions(components: &[Component]) -> Result<(), MasterError> {
    for comp in components {
        comp.fmu.require(match comp.fmu.version() {
            FmiVersion::Fmi2 => "fmi2Terminate",
            FmiVersion::Fmi3 => "fmi3Terminate",
        })?;
        let variables = &comp.fmu.variables;
        let mut accesses: Vec<(&Variable, bool)> = comp
            .connectors
            .iter()
            .filter_map(|k| match k.kind {
                ConnectorKind::Input => Some((&variables[k.variable], true)),
                ConnectorKind::Output => Some((&variables[k.variable], false)),
                _ => None,
            })
            .collect();
        accesses.extend(comp.parameters.iter().map(|(i, _)| (&variables[*i], true)));
        for (v, set) in accesses {
            comp.fmu.require(accessor_name(v, set))?;
        }
    }
    Ok(())
}
