//! The checks of a system's connections: both ends name a component (checked before any FMU
//! is opened), no transformations, the start is an output connector and the end an input
//! connector of the same type, at most one connection per input; and the inputs left
//! unconnected (a warning, as fmpy sets them to 0.0).

use std::path::Path;

use crate::error::MasterError;
use crate::ssd::{ConnectionElement, SystemElement};
use crate::system::error::connection_error;
use crate::system::structure::{Component, Connection, ConnectorKind};

/// The connections as written, with both ends naming a component of `names` and no
/// transformation; cheap, before any FMU is opened.
pub(crate) fn connection_elements<'a>(
    path: &Path,
    system: &'a SystemElement,
    names: &[&str],
) -> Result<Vec<&'a ConnectionElement>, MasterError> {
    let elements: Vec<&ConnectionElement> = system
        .connections
        .iter()
        .flat_map(|c| &c.connections)
        .collect();
    for c in &elements {
        for (role, element) in [
            ("startElement", &c.start_element),
            ("endElement", &c.end_element),
        ] {
            match element {
                None => {
                    return Err(connection_error(
                        path,
                        c.describe(),
                        format!(
                            "it has no {role}: connections to the system's own connectors \
                             are not supported; expected a component name ({})",
                            names.join(", ")
                        ),
                    ))
                }
                Some(e) if !names.contains(&e.as_str()) => {
                    return Err(connection_error(
                        path,
                        c.describe(),
                        format!(
                            "{role} \"{e}\" is not a component of system \"{}\"; expected \
                             one of: {}",
                            system.name,
                            names.join(", ")
                        ),
                    ))
                }
                _ => {}
            }
        }
        if c.has_transformation() {
            return Err(connection_error(
                path,
                c.describe(),
                "connection transformations are not supported".into(),
            ));
        }
    }
    Ok(elements)
}

/// Binds each connection to its components' connectors: output to input, same type, one per
/// input. The elements are those of [`connection_elements`] (both ends name components).
pub(crate) fn bind_connections(
    path: &Path,
    elements: &[&ConnectionElement],
    components: &[Component],
) -> Result<Vec<Connection>, MasterError> {
    let mut connections = Vec::new();
    for c in elements {
        let describe = c.describe();
        let end_of = |element: &str, connector: &str, role: &str, expected: ConnectorKind| {
            let ci = components
                .iter()
                .position(|k| k.name == element)
                .expect("connection_elements checked that both ends name components");
            let comp = &components[ci];
            let Some(ki) = comp.connectors.iter().position(|k| k.name == connector) else {
                let var_note = match comp.fmu.variable(connector) {
                    Some(v) => format!(
                        "its FMU has a variable \"{connector}\" (causality \"{}\"): declare \
                         it in the component's <Connectors>",
                        v.causality
                    ),
                    None => format!("and {} has no variable \"{connector}\"", comp.source),
                };
                return Err(connection_error(
                    path,
                    describe.clone(),
                    format!(
                        "{role} \"{connector}\" is not a connector of component \
                         \"{element}\"; {var_note}"
                    ),
                ));
            };
            let k = &comp.connectors[ki];
            if k.kind != expected {
                return Err(connection_error(
                    path,
                    describe.clone(),
                    format!(
                        "{role} {element}.{connector} is {} {} ({} causality \"{}\"); \
                         expected an {}",
                        if matches!(k.kind, ConnectorKind::Input | ConnectorKind::Output) {
                            "an"
                        } else {
                            "a"
                        },
                        k.kind.name(),
                        comp.source,
                        comp.fmu.variables[k.variable].causality,
                        expected.name()
                    ),
                ));
            }
            Ok((ci, ki))
        };
        let from = end_of(
            c.start_element.as_deref().unwrap_or_default(),
            &c.start_connector,
            "startConnector",
            ConnectorKind::Output,
        )?;
        let to = end_of(
            c.end_element.as_deref().unwrap_or_default(),
            &c.end_connector,
            "endConnector",
            ConnectorKind::Input,
        )?;
        let (from_type, to_type) = (
            components[from.0].connectors[from.1].ty,
            components[to.0].connectors[to.1].ty,
        );
        if !from_type.same_as(to_type) {
            return Err(connection_error(
                path,
                describe,
                format!(
                    "{}.{} is {} but {}.{} is {}; expected the same type",
                    components[from.0].name,
                    c.start_connector,
                    from_type.name(),
                    components[to.0].name,
                    c.end_connector,
                    to_type.name()
                ),
            ));
        }
        if let Some(other) = connections.iter().find(|o: &&Connection| o.to == to) {
            let source = &components[other.from.0];
            return Err(connection_error(
                path,
                describe,
                format!(
                    "input {}.{} is already connected to {}.{}; expected one connection per \
                     input",
                    components[to.0].name,
                    c.end_connector,
                    source.name,
                    source.connectors[other.from.1].name
                ),
            ));
        }
        connections.push(Connection { from, to });
    }
    Ok(connections)
}

/// A warning for every input connector no connection ends at.
pub(crate) fn unconnected_inputs(
    components: &[Component],
    connections: &[Connection],
) -> Vec<String> {
    let mut warnings = Vec::new();
    for (ci, comp) in components.iter().enumerate() {
        for (ki, k) in comp.connectors.iter().enumerate() {
            if k.kind == ConnectorKind::Input && !connections.iter().any(|c| c.to == (ci, ki)) {
                warnings.push(format!(
                    "input {}.{} is not connected: it is set to 0.0 every step (as fmpy)",
                    comp.name, k.name
                ));
            }
        }
    }
    warnings
}
