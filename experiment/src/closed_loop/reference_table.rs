//! A reference parsed once, with the text its tracker FMUs embed and the plan's corridor
//! ([`ReferenceTable`]).
//!
//! What must hold: the reference is parsed (and so checked) once and written once, into the
//! tracker FMU's resources, as the same text; a table goes only into the FMUs of its own
//! vehicle, whose controllers can read it.

use std::path::Path;

use quadload_physics::Params;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

use super::rig::{Rig, RigVehicle};
use crate::error::ExperimentError;
use crate::package::FmuSpec;

/// A reference of vehicle `V` parsed once, with the table text that its controller FMUs
/// embed, and the plan's corridor (the MPC's obstacle rows) when there is one. By default the
/// load vehicle's.
#[derive(Clone, Debug)]
pub struct ReferenceTable<const NX: usize = 8, const NU: usize = 2> {
    /// The closed loop of the vehicle whose states the table holds: only that vehicle's
    /// controllers embed it.
    pub rig: &'static Rig,
    pub reference: Reference<NX, NU>,
    pub csv: String,
    /// The text of the plan's `corridor.csv` (checked), embedded in the MPC beside the
    /// reference.
    pub corridor: Option<String>,
}

impl ReferenceTable {
    /// A load vehicle's `reference.csv` ([`ReferenceTable::load_for`]).
    pub fn load(path: &Path) -> Result<Self, ExperimentError> {
        Self::load_for::<Params>(path)
    }
}

impl<const NX: usize, const NU: usize> ReferenceTable<NX, NU> {
    /// Vehicle `V`'s `reference.csv` file: parsed (and so checked) once; its text is embedded
    /// unchanged. The `corridor.csv` that `quadload plan` writes beside it comes along when
    /// it exists.
    pub fn load_for<V: RigVehicle<NX, NU>>(path: &Path) -> Result<Self, ExperimentError> {
        let csv = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
        let reference = Reference::parse_for::<V>(&csv, &path.display().to_string())?;
        let beside = path.with_file_name(CORRIDOR_FILE);
        let table = Self {
            rig: V::rig(),
            reference,
            csv,
            corridor: None,
        };
        if beside.is_file() {
            table.with_corridor_file(&beside)
        } else {
            Ok(table)
        }
    }

    /// A reference held in memory (a plan just solved); `vehicle` is the planner's model,
    /// which gives the table's derived columns (the load vehicle's tension).
    pub fn from_reference<V: RigVehicle<NX, NU>>(
        reference: Reference<NX, NU>,
        vehicle: &V,
    ) -> Self {
        let csv = reference.to_csv(vehicle);
        Self {
            rig: V::rig(),
            reference,
            csv,
            corridor: None,
        }
    }

    /// With the corridor of `path` (parsed, and so checked, once).
    pub fn with_corridor_file(mut self, path: &Path) -> Result<Self, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
        Corridor::parse(&text, &path.display().to_string())?;
        self.corridor = Some(text);
        Ok(self)
    }

    /// The files a controller FMU embeds under `resources/`: none for an FMU of another
    /// vehicle, whose controllers could not read this table.
    pub fn resources(&self, spec: &FmuSpec) -> Vec<(String, Vec<u8>)> {
        let mut files = Vec::new();
        if spec.vehicle != self.rig.vehicle {
            return files;
        }
        if spec.takes_reference {
            files.push(("reference.csv".to_string(), self.csv.as_bytes().to_vec()));
        }
        if let (true, Some(corridor)) = (spec.takes_corridor, &self.corridor) {
            files.push((CORRIDOR_FILE.to_string(), corridor.as_bytes().to_vec()));
        }
        files
    }
}

/// The corridor's file name, beside the reference and in the MPC's resources.
pub const CORRIDOR_FILE: &str = "corridor.csv";
