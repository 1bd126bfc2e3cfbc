//! The closed loop as data: which components it has (each an FMU with a [`Role`]), which
//! outputs feed which inputs, and what is recorded. The SSP writer (`super::ssd`) and the
//! code that drives and reads a flown loop in process (a sweep's overrides and gust inputs,
//! the metrics' columns, all named `component.variable` through [`Role::component`]) take the
//! loop from here, so a component added to every loop (a sensor, an estimator) is one entry
//! in its rig's list ([`super::Rig::between`]) and nothing else.
//!
//! What must hold:
//! - the parts are in signal order, the plant first and the tracker last: the plant feeds
//!   the part after it, and so on, and the tracker commands the plant;
//! - each input of a part is connected from the nearest part upstream of it (walking the
//!   loop backwards, so the tracker is upstream of the plant) that has an output of the
//!   input's name, or offers one under that name ([`Part::offers`]); an input that no part
//!   feeds is an error naming it, unless the part lists it as open ([`Part::open_inputs`]:
//!   the plant's disturbance forces), when it stays at its start value or, declared free,
//!   is driven by the master;
//! - connections are listed source by source in stepping order: those of the parts between
//!   plant and tracker first (in signal order), then the tracker's, then the plant's (with
//!   no part between: the tracker's, then the plant's). The master's Gauss-Seidel steps the
//!   parts in that order, so at each communication point the sensor reads the plant's state
//!   of that instant, the estimator that reading (and the thrusts of the last period), the
//!   tracker the estimate of the same instant, and its command reaches the plant within the
//!   step;
//! - a part's connectors follow the loop from the plant: for each source in signal order,
//!   the inputs it feeds to the part, or, for the part itself, its outputs (each once)
//!   followed by its recorded outputs; the free inputs last. Kinds and types come from the
//!   model descriptions; a name that is not in a description is an error here, never a
//!   connector the master would refuse later.

use quadload_model_description::{Causality, ModelInfo, ValueType};

use crate::error::ExperimentError;
use crate::package::FmuSpec;

/// What a part does in the loop. A loop has at most one part of each role, so a role names
/// its part: [`Role::component`] is the part's name in the SSD and in the flown result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The vehicle: commanded by the tracker, its outputs the truth the metrics judge.
    Plant,
    /// What measures the plant (the robust-flight issue's sensor FMUs).
    Sensor,
    /// What estimates the state from the measurements for the tracker.
    Estimator,
    /// The tracking controller, last in the loop: it commands the plant.
    Tracker,
}

impl Role {
    /// The part's component name (`plant.y_L` is the plant's output `y_L` in a result).
    pub const fn component(self) -> &'static str {
        match self {
            Role::Plant => "plant",
            Role::Sensor => "sensor",
            Role::Estimator => "estimator",
            Role::Tracker => "controller",
        }
    }

    /// A result's column of this part's variable `name` (`plant.y_L`).
    pub fn column(self, name: &str) -> String {
        format!("{}.{name}", self.component())
    }
}

/// One part of a loop: its role and FMU, and what beyond its connections it shows.
#[derive(Clone, Copy, Debug)]
pub struct Part {
    pub role: Role,
    pub fmu: &'static FmuSpec,
    /// Outputs recorded beyond the connected ones (declared as unconnected output
    /// connectors).
    pub recorded: &'static [&'static str],
    /// Inputs that may stay unconnected, at their start values (the plant's disturbance
    /// forces).
    pub open_inputs: &'static [&'static str],
    /// Outputs offered downstream under another name, `(output, input name)`: an input of
    /// that name reads this output (a sensor's `y_L_measured` read as the tracker's `y_L`).
    pub offers: &'static [(&'static str, &'static str)],
}

impl Part {
    /// A part with nothing recorded, open or renamed.
    pub const fn new(role: Role, fmu: &'static FmuSpec) -> Part {
        Part {
            role,
            fmu,
            recorded: &[],
            open_inputs: &[],
            offers: &[],
        }
    }

    /// The output this part feeds an input named `input` from, if it has one.
    fn output_for(&self, input: &str) -> Option<&'static str> {
        let offered = self.offers.iter().find(|(_, name)| *name == input);
        let name = offered.map_or(input, |(output, _)| *output);
        let model: &'static ModelInfo = self.fmu.model;
        model
            .variable_by_name(name)
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.name.as_ref())
    }
}

/// A loop to wire: its parts in signal order, and what one flight adds to them.
#[derive(Clone, Debug)]
pub struct LoopSpec {
    pub parts: Vec<Part>,
    /// Outputs recorded beyond the parts' own lists (the MPC's `qp_solve_time` on request).
    pub extra_recorded: Vec<(Role, String)>,
    /// Open inputs declared as connectors, for the master to drive (a sweep's gust forces);
    /// each must be an input of its part that no connection feeds.
    pub free_inputs: Vec<(Role, String)>,
}

/// One connection: output `from.1` of part `from.0` to input `to.1` of part `to.0`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Wire {
    pub from: (usize, String),
    pub to: (usize, String),
}

/// One `ssd:Connector`: name, kind, type.
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: &'static str,
    pub value_type: ValueType,
}

/// A wired loop: its connections in stepping order, each part's connectors.
#[derive(Clone, Debug)]
pub struct Wiring {
    pub connections: Vec<Wire>,
    /// In the parts' order.
    pub connectors: Vec<Vec<Connector>>,
}

fn description_error(model: &ModelInfo, message: String) -> ExperimentError {
    ExperimentError::ModelDescription {
        model: model.model_identifier.to_string(),
        message,
    }
}

/// Connector `name` of `model`, as its description declares it.
pub fn connector(model: &ModelInfo, name: &str) -> Result<Connector, ExperimentError> {
    let v = model
        .variable_by_name(name)
        .ok_or_else(|| description_error(model, format!("no variable {name}")))?;
    let kind = match v.causality {
        Causality::Input => "input",
        Causality::Output => "output",
        other => {
            return Err(description_error(
                model,
                format!("{name} is a {other:?}, not an input or output"),
            ))
        }
    };
    Ok(Connector {
        name: name.to_string(),
        kind,
        value_type: v.value_type,
    })
}

impl LoopSpec {
    /// A loop of `parts` with nothing extra recorded or free.
    pub fn new(parts: Vec<Part>) -> LoopSpec {
        LoopSpec {
            parts,
            extra_recorded: Vec::new(),
            free_inputs: Vec::new(),
        }
    }

    /// The index of the part of `role`.
    pub fn index(&self, role: Role) -> Option<usize> {
        self.parts.iter().position(|p| p.role == role)
    }

    /// The part of `role`.
    pub fn part(&self, role: Role) -> Option<&Part> {
        self.parts.iter().find(|p| p.role == role)
    }

    /// The part that feeds input `input` of part `i`: the nearest upstream (see the module
    /// documentation), never `i` itself.
    fn source_of(&self, i: usize, input: &str) -> Option<(usize, &'static str)> {
        let n = self.parts.len();
        (1..n)
            .map(|back| (i + n - back) % n)
            .find_map(|j| self.parts[j].output_for(input).map(|output| (j, output)))
    }

    /// The connections and connectors (see the module documentation).
    pub fn wire(&self) -> Result<Wiring, ExperimentError> {
        let n = self.parts.len();
        if n < 2 || self.parts[0].role != Role::Plant || self.parts[n - 1].role != Role::Tracker {
            return Err(ExperimentError::ModelDescription {
                model: "(closed loop)".into(),
                message: "the parts must run from the plant to the tracker".into(),
            });
        }
        for (role, _) in self.extra_recorded.iter().chain(&self.free_inputs) {
            if self.index(*role).is_none() {
                return Err(ExperimentError::ModelDescription {
                    model: "(closed loop)".into(),
                    message: format!("the loop has no {}", role.component()),
                });
            }
        }

        // Every input fed from upstream, in each part's description order.
        let mut wires = Vec::new();
        let mut unfed: Vec<Vec<&str>> = vec![Vec::new(); n];
        for (i, part) in self.parts.iter().enumerate() {
            let model = part.fmu.model;
            let inputs = model
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Input);
            for input in inputs {
                let name = input.name.as_ref();
                match self.source_of(i, name) {
                    Some((j, output)) => wires.push(Wire {
                        from: (j, output.to_string()),
                        to: (i, name.to_string()),
                    }),
                    None if part.open_inputs.contains(&name) => unfed[i].push(name),
                    None => {
                        return Err(description_error(
                            model,
                            format!(
                                "input {name} of the {} is fed by no part of the loop",
                                part.role.component()
                            ),
                        ))
                    }
                }
            }
        }
        // Signal order: by source from the plant on, each source's wires by destination
        // along the loop, then by the destination's input order (a stable sort).
        let rank = |from: usize, to: usize| (to + n - from) % n;
        wires.sort_by_key(|w| (w.from.0, rank(w.from.0, w.to.0)));

        let mut connectors = Vec::with_capacity(n);
        for (p, part) in self.parts.iter().enumerate() {
            let model = part.fmu.model;
            let mut list: Vec<Connector> = Vec::new();
            let push = |list: &mut Vec<Connector>, name: &str| {
                if !list.iter().any(|c| c.name == name) {
                    list.push(connector(model, name)?);
                }
                Ok::<(), ExperimentError>(())
            };
            for source in 0..n {
                for w in wires.iter().filter(|w| w.from.0 == source) {
                    if w.from.0 == p {
                        push(&mut list, &w.from.1)?;
                    }
                    if w.to.0 == p {
                        push(&mut list, &w.to.1)?;
                    }
                }
                if source == p {
                    let extra = self
                        .extra_recorded
                        .iter()
                        .filter(|(role, _)| *role == part.role)
                        .map(|(_, name)| name.as_str());
                    for name in part.recorded.iter().copied().chain(extra) {
                        push(&mut list, name)?;
                    }
                }
            }
            for (_, name) in self.free_inputs.iter().filter(|(r, _)| *r == part.role) {
                if !unfed[p].contains(&name.as_str()) {
                    return Err(description_error(
                        model,
                        format!("{name} is not an input the loop leaves free"),
                    ));
                }
                push(&mut list, name)?;
            }
            connectors.push(list);
        }
        // Stepping order: the parts between first, then the tracker's wires, then the
        // plant's (parts 1.., then 0).
        let mut connections = wires;
        connections.sort_by_key(|w| (w.from.0 + n - 1) % n);
        Ok(Wiring {
            connections,
            connectors,
        })
    }
}
