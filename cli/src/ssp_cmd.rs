//! `quadload ssp`: the closed loop plant + controller as an SSP 1.0 package.
//!
//! `quadload ssp --controller lqr|mpc --reference reference.csv --out DIR [--plant-m-L M]
//! [--f-max F] [--rigid-rod] [--record-qp-time]` writes `DIR/QuadLoadLqr.ssp` (or `QuadLoadMpc.ssp`): `SystemStructure.ssd`
//! and, under `resources/`, `QuadLoadPlant.fmu` and the controller FMU with the reference
//! embedded in its resources. Components `plant` and `controller`; connections controller
//! `F1`, `F2` -> plant inputs (first, so that Gauss-Seidel steps the controller first: no
//! delay) and plant `y_L .. dphi_Q` -> controller inputs of the same names; the plant also exposes `y_Q z_Q T cable_slack`, the controller `y_L_ref z_L_ref
//! tracking_error` as (unconnected) output connectors, so that they are recorded. Parameter
//! values (inline ParameterBindings): the plant's load mass `m_L` and its initial state (the
//! reference's first row), the controller's `F_min` and `F_max`. DefaultExperiment: start at
//! the reference's start, stop 2 s after its end. The SSD validates against the SSP 1.0 schema
//! that fmpy ships, and `fmpy.ssp.simulation.simulate_ssp` runs the package unchanged.
//! `--rigid-rod` adds the plant's Boolean `rigid_rod = true` to its binding (rod scenarios),
//! `--record-qp-time` the MPC's `qp_solve_time` output connector; without them the SSD is
//! unchanged.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use quadload_model_description::files;
use zip::write::SimpleFileOptions;

use crate::package::{all_fmus, library_search_dirs, write_fmu};

/// The plant's state outputs, which are the controller's inputs.
pub const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];

/// Arguments of `quadload ssp`.
#[derive(clap::Args, Debug, Clone)]
pub struct SspArgs {
    /// The tracking controller: lqr (LqrTracker.fmu) or mpc (MpcTracker.fmu).
    #[arg(long, value_parser = ["lqr", "mpc"])]
    pub controller: String,
    /// Reference table (reference.csv of `quadload plan`), embedded in the controller FMU.
    #[arg(long)]
    pub reference: PathBuf,
    /// Folder to write the .ssp into (created if missing).
    #[arg(long, default_value = "out/ssp")]
    pub out: PathBuf,
    /// The plant's load mass in kg (default: the plant's own, 0.08).
    #[arg(long = "plant-m-L")]
    pub plant_m_l: Option<f64>,
    /// The controller's upper rotor thrust limit in N (default: the controller's own).
    #[arg(long)]
    pub f_max: Option<f64>,
    /// The controller's lower rotor thrust limit in N (default: the controller's own).
    #[arg(long)]
    pub f_min: Option<f64>,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Set the plant's `rigid_rod = true` (a rod instead of a cable; default: the plant's own,
    /// a cable, and no binding is written).
    #[arg(long)]
    pub rigid_rod: bool,
    /// Also record the MPC's `qp_solve_time` (an extra unconnected output connector; ignored
    /// for the LQR).
    #[arg(long)]
    pub record_qp_time: bool,
}

/// One `ssd:ParameterBinding` with inline values (name, value) of Real parameters and
/// (name, value) of Boolean ones.
fn binding(set_name: &str, values: &[(&str, f64)], booleans: &[(&str, bool)]) -> String {
    let mut s = String::new();
    s.push_str("      <ssd:ParameterBindings>\n        <ssd:ParameterBinding>\n          <ssd:ParameterValues>\n");
    let _ = writeln!(
        s,
        "            <ssv:ParameterSet version=\"1.0\" name=\"{set_name}\">\n              <ssv:Parameters>"
    );
    for (name, value) in values {
        let _ = writeln!(
            s,
            "                <ssv:Parameter name=\"{name}\"><ssv:Real value=\"{value:?}\"/></ssv:Parameter>"
        );
    }
    for (name, value) in booleans {
        let _ = writeln!(
            s,
            "                <ssv:Parameter name=\"{name}\"><ssv:Boolean value=\"{value}\"/></ssv:Parameter>"
        );
    }
    s.push_str("              </ssv:Parameters>\n            </ssv:ParameterSet>\n          </ssd:ParameterValues>\n        </ssd:ParameterBinding>\n      </ssd:ParameterBindings>\n");
    s
}

fn connectors(list: &[(&str, &str, &str)]) -> String {
    let mut s = String::from("      <ssd:Connectors>\n");
    for (name, kind, ty) in list {
        let _ = writeln!(
            s,
            "        <ssd:Connector name=\"{name}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>"
        );
    }
    s.push_str("      </ssd:Connectors>\n");
    s
}

/// Options of the closed loop beyond those of [`system_structure`].
#[derive(Clone, Copy, Debug, Default)]
pub struct SystemExtras {
    /// Bind the plant's `rigid_rod = true` (false: no binding, the plant's own cable).
    pub rigid_rod: bool,
    /// Add the MPC's `qp_solve_time` as an unconnected output connector (MPC only).
    pub record_qp_time: bool,
}

/// The text of `SystemStructure.ssd` for the closed loop.
#[allow(clippy::too_many_arguments)]
pub fn system_structure(
    controller_id: &str,
    initial_state: &[f64; 8],
    plant_m_l: f64,
    f_min: f64,
    f_max: f64,
    start: f64,
    stop: f64,
) -> String {
    system_structure_with(
        controller_id,
        initial_state,
        plant_m_l,
        f_min,
        f_max,
        start,
        stop,
        SystemExtras::default(),
    )
}

/// As [`system_structure`], with [`SystemExtras`].
#[allow(clippy::too_many_arguments)]
pub fn system_structure_with(
    controller_id: &str,
    initial_state: &[f64; 8],
    plant_m_l: f64,
    f_min: f64,
    f_max: f64,
    start: f64,
    stop: f64,
    extras: SystemExtras,
) -> String {
    let mut plant_conns: Vec<(&str, &str, &str)> =
        STATES.iter().map(|s| (*s, "output", "Real")).collect();
    plant_conns.extend([
        ("y_Q", "output", "Real"),
        ("z_Q", "output", "Real"),
        ("T", "output", "Real"),
        ("cable_slack", "output", "Boolean"),
        ("F1", "input", "Real"),
        ("F2", "input", "Real"),
    ]);
    let mut ctrl_conns: Vec<(&str, &str, &str)> =
        STATES.iter().map(|s| (*s, "input", "Real")).collect();
    ctrl_conns.extend([
        ("F1", "output", "Real"),
        ("F2", "output", "Real"),
        ("y_L_ref", "output", "Real"),
        ("z_L_ref", "output", "Real"),
        ("tracking_error", "output", "Real"),
    ]);
    if extras.record_qp_time && controller_id == "MpcTracker" {
        ctrl_conns.push(("qp_solve_time", "output", "Real"));
    }
    let mut plant_params: Vec<(&str, f64)> = vec![("m_L", plant_m_l)];
    plant_params.extend(STATES.iter().copied().zip(initial_state.iter().copied()));
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"QuadLoad{}\" generationTool=\"quadload ssp\">",
        &controller_id[..3]
    );
    s.push_str("  <ssd:System name=\"closed_loop\" description=\"QuadLoadPlant tracked by ");
    s.push_str(controller_id);
    s.push_str("\">\n    <ssd:Elements>\n");
    s.push_str("    <ssd:Component name=\"plant\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/QuadLoadPlant.fmu\">\n");
    s.push_str(&connectors(&plant_conns));
    let plant_bools: &[(&str, bool)] = if extras.rigid_rod {
        &[("rigid_rod", true)]
    } else {
        &[]
    };
    s.push_str(&binding("plant", &plant_params, plant_bools));
    s.push_str("    </ssd:Component>\n");
    let _ = writeln!(
        s,
        "    <ssd:Component name=\"controller\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{controller_id}.fmu\">"
    );
    s.push_str(&connectors(&ctrl_conns));
    s.push_str(&binding(
        "controller",
        &[("F_min", f_min), ("F_max", f_max)],
        &[],
    ));
    s.push_str("    </ssd:Component>\n    </ssd:Elements>\n    <ssd:Connections>\n");
    // The controller's connections first: in Gauss-Seidel (connection order) the controller
    // then steps first and its command reaches the plant without delay.
    for f in ["F1", "F2"] {
        let _ = writeln!(
            s,
            "      <ssd:Connection startElement=\"controller\" startConnector=\"{f}\" endElement=\"plant\" endConnector=\"{f}\"/>"
        );
    }
    for st in STATES {
        let _ = writeln!(
            s,
            "      <ssd:Connection startElement=\"plant\" startConnector=\"{st}\" endElement=\"controller\" endConnector=\"{st}\"/>"
        );
    }
    s.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    let _ = writeln!(
        s,
        "  <ssd:DefaultExperiment startTime=\"{start:?}\" stopTime=\"{stop:?}\"/>"
    );
    s.push_str("</ssd:SystemStructureDescription>\n");
    s
}

/// Runs `quadload ssp`; returns the path written.
pub fn run(args: &SspArgs) -> Result<PathBuf, String> {
    let reference =
        quadload_reference::Reference::load(&args.reference).map_err(|e| e.to_string())?;
    // The controllers' declared thrust limits: (F_min, F_max).
    let (controller_id, controller_xml, (start_f_min, start_f_max)) = match args.controller.as_str()
    {
        "lqr" => {
            let start = quadload_fmu_controller::lqr_description::START;
            ("LqrTracker", files::LQR, (start.F_min, start.F_max))
        }
        "mpc" => {
            let start = quadload_fmu_controller::mpc_description::START;
            ("MpcTracker", files::MPC, (start.F_min, start.F_max))
        }
        other => return Err(format!("unknown controller \"{other}\" (lqr or mpc)")),
    };
    let plant_m_l = match args.plant_m_l {
        Some(m) => m,
        None => quadload_plant::model_description::START.m_L,
    };
    let f_max = match args.f_max {
        Some(f) => f,
        None => start_f_max,
    };
    let f_min = match args.f_min {
        Some(f) => f,
        None => start_f_min,
    };
    for (name, v) in [
        ("--plant-m-L", plant_m_l),
        ("--f-max", f_max),
        ("--f-min", f_min),
    ] {
        if !v.is_finite() {
            return Err(format!("{name} {v} must be finite"));
        }
    }
    if plant_m_l <= 0.0 {
        return Err(format!("--plant-m-L {plant_m_l} must be positive"));
    }
    if f_max <= f_min {
        return Err(format!("--f-max {f_max} must exceed --f-min {f_min}"));
    }
    let mut x0 = [0.0; 8];
    for (k, x) in x0.iter_mut().enumerate() {
        *x = reference.states[0][k];
    }
    let ssd = system_structure_with(
        controller_id,
        &x0,
        plant_m_l,
        f_min,
        f_max,
        reference.start_time(),
        reference.end_time() + 2.0,
        SystemExtras {
            rigid_rod: args.rigid_rod,
            record_qp_time: args.record_qp_time,
        },
    );

    // The FMUs, built into a scratch folder with the project's own packaging.
    let scratch = tempfile::Builder::new()
        .prefix("quadload-ssp")
        .tempdir()
        .map_err(|e| format!("temporary folder: {e}"))?;
    let dirs = library_search_dirs(args.lib_dir.as_deref());
    let embedded = vec![(
        "reference.csv".to_string(),
        std::fs::read(&args.reference).map_err(|e| format!("{}: {e}", args.reference.display()))?,
    )];
    let specs = all_fmus();
    let plant_spec = specs
        .iter()
        .find(|s| s.xml == files::PLANT)
        .ok_or("no plant FMU spec")?;
    let ctrl_spec = specs
        .iter()
        .find(|s| s.xml == controller_xml)
        .ok_or("no controller FMU spec")?;
    let plant_fmu = write_fmu(plant_spec, &dirs, scratch.path(), &[])?;
    let ctrl_fmu = write_fmu(ctrl_spec, &dirs, scratch.path(), &embedded)?;

    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let name = format!("QuadLoad{}.ssp", &controller_id[..3]);
    let target = args.out.join(&name);
    let partial = args.out.join(format!(".{name}.partial"));
    let written = write_ssp(&partial, &ssd, &[&plant_fmu, &ctrl_fmu]);
    match written {
        Ok(()) => {
            std::fs::rename(&partial, &target).map_err(|e| format!("{}: {e}", target.display()))?;
            Ok(target)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            Err(e)
        }
    }
}

fn write_ssp(path: &Path, ssd: &str, fmus: &[&Path]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let err = |e: zip::result::ZipError| format!("{}: {e}", path.display());
    let ioerr = |e: std::io::Error| format!("{}: {e}", path.display());
    zip.start_file("SystemStructure.ssd", opts).map_err(err)?;
    zip.write_all(ssd.as_bytes()).map_err(ioerr)?;
    zip.add_directory("resources/", opts).map_err(err)?;
    for fmu in fmus {
        let bytes = std::fs::read(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        let name = fmu.file_name().and_then(|n| n.to_str()).unwrap_or("x.fmu");
        // FMUs are zip archives already: stored, not deflated again.
        zip.start_file(
            format!("resources/{name}"),
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored),
        )
        .map_err(err)?;
        zip.write_all(&bytes).map_err(ioerr)?;
    }
    zip.finish().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extras_are_opt_in() {
        let x0 = [0.0; 8];
        let plain = system_structure("MpcTracker", &x0, 0.08, 0.0, 5.7, 0.0, 5.0);
        let default = system_structure_with(
            "MpcTracker",
            &x0,
            0.08,
            0.0,
            5.7,
            0.0,
            5.0,
            SystemExtras::default(),
        );
        assert_eq!(plain, default);
        assert!(!plain.contains("rigid_rod") && !plain.contains("qp_solve_time"));
        let extras = SystemExtras {
            rigid_rod: true,
            record_qp_time: true,
        };
        let mpc = system_structure_with("MpcTracker", &x0, 0.08, 0.0, 5.7, 0.0, 5.0, extras);
        assert!(mpc.contains(
            "<ssv:Parameter name=\"rigid_rod\"><ssv:Boolean value=\"true\"/></ssv:Parameter>"
        ));
        assert!(mpc.contains("<ssd:Connector name=\"qp_solve_time\" kind=\"output\">"));
        let lqr = system_structure_with("LqrTracker", &x0, 0.08, 0.0, 5.7, 0.0, 5.0, extras);
        assert!(lqr.contains("rigid_rod") && !lqr.contains("qp_solve_time"));
    }
}
