//! The checks of a system's parameter values: the system's ParameterBindings (names
//! `component.variable`), then each component's own (names relative to the component), inline
//! or from an `.ssv` source, `prefix` stripped; every value names a settable variable of its
//! component, has its type and converts to it.

use std::path::Path;

use crate::error::MasterError;
use crate::ssd::{
    parse_ssv, ComponentElement, ParameterBindingElement, ParameterValue, SystemElement,
};
use crate::system::error::ssd_error;
use crate::system::structure::Component;
use crate::value::convert_value;

/// Whose bindings are read: the system's, or a component's (by index).
#[derive(Clone, Copy)]
enum Owner<'a> {
    System,
    Component(usize, &'a str),
}

/// Sets each component's `parameters` from the bindings of `system` and of `elements` (the
/// components as written, in the order of `components`).
pub(crate) fn bind_parameters(
    path: &Path,
    base: &Path,
    system: &SystemElement,
    elements: &[&ComponentElement],
    components: &mut [Component],
) -> Result<(), MasterError> {
    let mut by_component: Vec<Vec<ParameterValue>> = vec![Vec::new(); components.len()];
    let owners = std::iter::once((Owner::System, system.parameter_bindings.as_ref())).chain(
        elements.iter().enumerate().map(|(ci, c)| {
            (
                Owner::Component(ci, c.name.as_str()),
                c.parameter_bindings.as_ref(),
            )
        }),
    );
    for (owner, bindings) in owners {
        for binding in bindings.iter().flat_map(|b| &b.bindings) {
            let values = binding_values(path, base, owner, binding)?;
            match owner {
                Owner::System => {
                    for v in values {
                        let Some((ci, rest)) = components.iter().enumerate().find_map(|(i, c)| {
                            v.name
                                .strip_prefix(c.name.as_str())
                                .and_then(|r| r.strip_prefix('.'))
                                .map(|r| (i, r.to_string()))
                        }) else {
                            return Err(ssd_error(
                                path,
                                format!(
                                    "system parameter \"{}\" does not name a component's \
                                     variable (expected component.variable)",
                                    v.name
                                ),
                            ));
                        };
                        by_component[ci].push(ParameterValue { name: rest, ..v });
                    }
                }
                Owner::Component(ci, _) => by_component[ci].extend(values),
            }
        }
    }
    for (comp, values) in components.iter_mut().zip(by_component) {
        for p in values {
            let model = format!("component \"{}\" ({})", comp.name, comp.source);
            let Some((index, var)) = comp
                .fmu
                .variables
                .iter()
                .enumerate()
                .find(|(_, v)| v.name == p.name)
            else {
                return Err(MasterError::UnknownVariable {
                    model,
                    role: "parameter",
                    name: p.name,
                });
            };
            if !p.ty.same_as(var.ty) {
                return Err(ssd_error(
                    path,
                    format!(
                        "{model}: parameter \"{}\" is given as {} but the variable is {}",
                        p.name,
                        p.ty.name(),
                        var.ty.name()
                    ),
                ));
            }
            if !var.settable_in_instantiated() && !var.settable_in_initialization_mode() {
                return Err(MasterError::NotSettable {
                    model,
                    name: p.name,
                    reason: format!(
                        "causality=\"{}\", variability=\"{}\"",
                        var.causality, var.variability
                    ),
                });
            }
            let value = convert_value(var, &p.value)?;
            comp.parameters.push((index, value));
        }
    }
    Ok(())
}

/// The values of one ParameterBinding (inline, or from its `.ssv` source), prefix removed.
fn binding_values(
    path: &Path,
    base: &Path,
    owner: Owner,
    binding: &ParameterBindingElement,
) -> Result<Vec<ParameterValue>, MasterError> {
    let here = match owner {
        Owner::System => "the system's parameter binding".to_string(),
        Owner::Component(_, name) => format!("component \"{name}\", parameter binding"),
    };
    if binding.mapping.is_some() {
        return Err(ssd_error(
            path,
            format!("{here}: parameter mappings are not supported"),
        ));
    }
    if let Some(t) = &binding.binding_type {
        if t != "application/x-ssp-parameter-set" {
            return Err(ssd_error(
                path,
                format!("{here}: type \"{t}\" is not supported (application/x-ssp-parameter-set)"),
            ));
        }
    }
    let mut values = Vec::new();
    let without_value = |e: MasterError| ssd_error(path, format!("{here}: {e}"));
    if let Some(src) = &binding.source {
        let file = base.join(src.strip_prefix("file:").unwrap_or(src));
        let xml = std::fs::read_to_string(&file)
            .map_err(|e| ssd_error(path, format!("{here}: source \"{src}\": {e}")))?;
        let set = parse_ssv(&xml)
            .map_err(|e| ssd_error(path, format!("{here}: source \"{src}\": {e}")))?;
        values.extend(set.values().map_err(without_value)?);
    }
    if let Some(set) = binding
        .values
        .as_ref()
        .and_then(|v| v.parameter_set.as_ref())
    {
        values.extend(set.values().map_err(without_value)?);
    }
    if let Some(prefix) = binding.prefix.as_deref().filter(|p| !p.is_empty()) {
        for v in &mut values {
            if let Some(rest) = v.name.strip_prefix(prefix) {
                v.name = rest.to_string();
            }
        }
    }
    Ok(values)
}
