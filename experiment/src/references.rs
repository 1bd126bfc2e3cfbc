//! Every FMU of the project as an FMI 2.0 archive, the controllers embedding the reference
//! of their vehicle (checked first), the MPCs also the corridor.csv beside it when there is
//! one (`quadload fmu --out DIR [--reference reference.csv]...`, the Python package's
//! `build_fmus`).
//!
//! What must hold: a reference table goes into the controllers of the vehicle whose states
//! its header names (`time,y_L,z_L,...` the load vehicle's: LqrTracker, MpcTracker;
//! `time,y,z,phi,...` the plain quadrotor's: QuadrotorLqr, QuadrotorMpc), parsed as that
//! vehicle's table; at most one table per vehicle; a table of no known vehicle is refused.

use std::path::{Path, PathBuf};

use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Params, Vehicle};

use crate::closed_loop::ReferenceTable;
use crate::error::ExperimentError;
use crate::package::{self, FmuSpec};
use crate::package_fmi3;

/// The files a table gives an FMU to embed under `resources/` (name, bytes).
type FilesFor = Box<dyn Fn(&FmuSpec) -> Vec<(String, Vec<u8>)>>;

/// A table to embed in the controllers of one vehicle.
struct Embedded {
    vehicle: &'static str,
    files: FilesFor,
}

/// A vehicle whose controllers `quadload fmu` packages: its name and its table's state
/// columns.
struct Candidate {
    name: &'static str,
    states: &'static [&'static str],
    header: fn() -> String,
}

const CANDIDATES: [Candidate; 2] = [
    Candidate {
        name: <Params as Vehicle<8, 2>>::NAME,
        states: &<Params as Vehicle<8, 2>>::STATE_NAMES,
        header: quadload_reference::header::<Params, 8, 2>,
    },
    Candidate {
        name: <QuadrotorParams as Vehicle<6, 2>>::NAME,
        states: &<QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES,
        header: quadload_reference::header::<QuadrotorParams, 6, 2>,
    },
];

/// The vehicle whose every state the header of `text` names as a column (exact names, so the
/// plain quadrotor's `y` is not matched by the load vehicle's `y_L`). A header that names the
/// states of no vehicle, or of both, is refused naming the file and the expected headers.
fn vehicle_of(text: &str, path: &Path) -> Result<&'static str, ExperimentError> {
    let header = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let matching: Vec<&Candidate> = CANDIDATES
        .iter()
        .filter(|c| c.states.iter().all(|name| columns.contains(name)))
        .collect();
    match matching.as_slice() {
        [one] => Ok(one.name),
        _ => {
            let expected = CANDIDATES
                .iter()
                .map(|c| format!("the {}'s {}", c.name, (c.header)()))
                .collect::<Vec<_>>()
                .join(" or ");
            let what = if matching.is_empty() {
                "names the states of no vehicle"
            } else {
                "names the states of more than one vehicle"
            };
            Err(ExperimentError::BadOption {
                option: "--reference",
                value: path.display().to_string(),
                expected: format!("line 1: the header {what} (expected {expected})"),
            })
        }
    }
}

/// The table at `path` (checked as its vehicle's), with the corridor beside it (checked).
fn embedded(path: &Path) -> Result<Embedded, ExperimentError> {
    let csv = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
    let vehicle = vehicle_of(&csv, path)?;
    let files: FilesFor = if vehicle == <QuadrotorParams as Vehicle<6, 2>>::NAME {
        let table = ReferenceTable::<6, 2>::load_for::<QuadrotorParams>(path)?;
        Box::new(move |spec| table.resources(spec))
    } else {
        let table = ReferenceTable::load(path)?;
        Box::new(move |spec| table.resources(spec))
    };
    Ok(Embedded { vehicle, files })
}

/// The tables of `references`, at most one per vehicle (a second one is refused, naming it).
fn embedded_tables(references: &[PathBuf]) -> Result<Vec<Embedded>, ExperimentError> {
    let mut tables: Vec<Embedded> = Vec::new();
    for path in references {
        let table = embedded(path)?;
        if tables.iter().any(|t| t.vehicle == table.vehicle) {
            return Err(ExperimentError::BadOption {
                option: "--reference",
                value: path.display().to_string(),
                expected: format!(
                    "is a second table for the {}: give one reference per vehicle",
                    table.vehicle
                ),
            });
        }
        tables.push(table);
    }
    Ok(tables)
}

/// The files each table gives its own vehicle's FMUs.
fn resources_of(tables: &[Embedded], spec: &FmuSpec) -> Vec<(String, Vec<u8>)> {
    tables.iter().flat_map(|t| (t.files)(spec)).collect()
}

/// Writes every FMU into `out`, each table of `references` embedded in the controllers of
/// its vehicle (at most one per vehicle); returns the archives written.
pub fn write_fmus(
    lib_dirs: &[PathBuf],
    out: &Path,
    references: &[PathBuf],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let tables = embedded_tables(references)?;
    package::write_all(lib_dirs, out, |spec| resources_of(&tables, spec))
}

/// Writes every FMU as FMI 3.0 into `out/fmi3` ([`package_fmi3::FOLDER`]), with the same
/// embedded tables as [`write_fmus`]; returns the archives written.
pub fn write_fmus_fmi3(
    lib_dirs: &[PathBuf],
    out: &Path,
    references: &[PathBuf],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let tables = embedded_tables(references)?;
    package_fmi3::write_all3(lib_dirs, &out.join(package_fmi3::FOLDER), |spec| {
        resources_of(&tables, spec)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vehicle(header: &str) -> Result<&'static str, String> {
        vehicle_of(&format!("\n{header}\n0,1\n"), Path::new("r.csv")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_vehicle_is_the_one_whose_every_state_the_header_names() {
        let load = "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T";
        let plain = "time,y,z,phi,dy,dz,dphi,F1,F2";
        assert_eq!(vehicle(load), Ok("quadrotor with load"));
        assert_eq!(vehicle(plain), Ok("quadrotor"));
        // Columns in another order, with spaces and extra columns, are still named exactly.
        assert_eq!(
            vehicle(" dphi , time,z,y,phi,dy,dz,F2,F1,x"),
            Ok("quadrotor")
        );
        // The load vehicle's names contain the plain quadrotor's as prefixes, not as names.
        assert_eq!(
            vehicle(&format!("{load},y_Q,z_Q")),
            Ok("quadrotor with load")
        );
    }

    #[test]
    fn a_header_of_no_vehicle_or_of_both_is_refused_naming_the_file_and_the_headers() {
        let none = vehicle("time,y,z,phi,dy,dz,F1,F2").unwrap_err();
        assert!(
            none.contains("r.csv") && none.contains("no vehicle"),
            "{none}"
        );
        assert!(none.contains("time,y,z,phi,dy,dz,dphi,F1,F2"), "{none}");
        assert!(none.contains("time,y_L,z_L,phi_L"), "{none}");
        let both = vehicle("time,y,z,phi,dy,dz,dphi,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q")
            .unwrap_err();
        assert!(both.contains("more than one vehicle"), "{both}");
        assert!(vehicle("").unwrap_err().contains("no vehicle"));
    }
}
