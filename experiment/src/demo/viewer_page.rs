//! The demo's interactive viewer: every flight of a scenario on one self-contained page,
//! `DIR/<scenario>/viewer.html` (`quadload-viewer`: the bodies as placed polygons, the
//! reference as a ghost, play, scrub, the linked plots), linked from the report.
//!
//! What must hold: the page is assembled from the run files the demo wrote (each flight's
//! result CSV, its run record naming the reference it tracked) and the scenario file it
//! planned, exactly as `quadload view` would assemble each of them, so the report's numbers
//! and the page's agree; a flight the viewer cannot read fails the demo, naming it.

use std::path::{Path, PathBuf};

use quadload_viewer::files::{read_flight, FlightFiles};
use quadload_viewer::page::{self, Page};

use crate::error::ExperimentError;

/// Writes `dir/viewer.html` with the flights `results` (in this order) of the scenario
/// `scenario_file`; returns the page's path and size in bytes.
pub fn write(
    dir: &Path,
    scenario_name: &str,
    scenario_file: &Path,
    scenarios_dir: &Path,
    results: &[PathBuf],
) -> Result<(PathBuf, u64), ExperimentError> {
    let mut flights = Vec::with_capacity(results.len());
    for result in results {
        let files = FlightFiles {
            result: result.clone(),
            reference: None,
            corridor: None,
            no_corridor: false,
            scenario: Some(scenario_file.to_path_buf()),
            scenarios_dir: scenarios_dir.to_path_buf(),
            title: None,
            thrust_limits: None,
            extra_panels: Vec::new(),
        };
        let opened = read_flight(&files).map_err(|e| ExperimentError::Io {
            path: result.clone(),
            message: format!("the viewer cannot read this flight: {e}"),
        })?;
        flights.push(opened.flight);
    }
    let path = dir.join("viewer.html");
    let page = Page {
        title: format!("{scenario_name}: the demo's {} flights", flights.len()),
        flights,
    };
    let bytes = page::write(&page, &path).map_err(|e| ExperimentError::Io {
        path: path.clone(),
        message: e.to_string(),
    })?;
    Ok((path, bytes))
}
