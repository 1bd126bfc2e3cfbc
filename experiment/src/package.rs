//! Building `.fmu` archives: `modelDescription.xml` (byte for byte the hand-written file),
//! `binaries/linux64/<id>.so`, `documentation/index.html` written from the description, and
//! `resources/`.

use std::fmt::Write as _;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use quadload_fmu_controller::{
    lqr_description, mpc_description, quadrotor_lqr_description, quadrotor_mpc_description,
};
use quadload_fmu_estimation::{
    load_estimator_description, load_sensor_description, quadrotor_estimator_description,
    quadrotor_sensor_description,
};
use quadload_fmu_quadrotor::model_description as quadrotor_description;
use quadload_model_description::{files, ModelInfo, Start};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Params, Vehicle};
use quadload_plant::model_description as plant_description;
use zip::write::SimpleFileOptions;

use crate::error::ExperimentError;

/// One FMU the project ships: its model description and the cdylib that implements it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FmuSpec {
    /// The hand-written XML, shipped byte for byte.
    pub xml: &'static str,
    /// The same description as the generated table (no parsing at run time).
    pub model: &'static ModelInfo,
    /// File name of the compiled library, e.g. `libquadload_plant.so`.
    pub library: &'static str,
    /// Does it read a reference table (embedded as `resources/reference.csv`)?
    pub takes_reference: bool,
    /// Does it read the plan's corridor (embedded as `resources/corridor.csv`)?
    pub takes_corridor: bool,
    /// The vehicle it models or controls (`Vehicle::NAME`): a controller embeds only a
    /// reference of its own vehicle.
    pub vehicle: &'static str,
}

/// `QuadLoadPlant.fmu`.
pub const PLANT: FmuSpec = FmuSpec {
    xml: files::PLANT,
    model: &plant_description::MODEL,
    library: "libquadload_plant.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: Params::NAME,
};
/// `QuadrotorPlant.fmu`: the plain quadrotor, without a load.
pub const QUADROTOR: FmuSpec = FmuSpec {
    xml: files::QUADROTOR,
    model: &quadrotor_description::MODEL,
    library: "libquadload_quadrotor.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: QuadrotorParams::NAME,
};
/// `LqrTracker.fmu`.
pub const LQR: FmuSpec = FmuSpec {
    xml: files::LQR,
    model: &lqr_description::MODEL,
    library: "libquadload_lqr.so",
    takes_reference: true,
    takes_corridor: false,
    vehicle: Params::NAME,
};
/// `MpcTracker.fmu`.
pub const MPC: FmuSpec = FmuSpec {
    xml: files::MPC,
    model: &mpc_description::MODEL,
    library: "libquadload_mpc.so",
    takes_reference: true,
    takes_corridor: true,
    vehicle: Params::NAME,
};
/// `QuadrotorLqr.fmu`: the LQR tracker of the plain quadrotor.
pub const QUADROTOR_LQR: FmuSpec = FmuSpec {
    xml: files::QUADROTOR_LQR,
    model: &quadrotor_lqr_description::MODEL,
    library: "libquadload_quadrotor_lqr.so",
    takes_reference: true,
    takes_corridor: false,
    vehicle: QuadrotorParams::NAME,
};
/// `QuadrotorMpc.fmu`: the MPC tracker of the plain quadrotor.
pub const QUADROTOR_MPC: FmuSpec = FmuSpec {
    xml: files::QUADROTOR_MPC,
    model: &quadrotor_mpc_description::MODEL,
    library: "libquadload_quadrotor_mpc.so",
    takes_reference: true,
    takes_corridor: true,
    vehicle: QuadrotorParams::NAME,
};

/// `QuadLoadSensor.fmu`: the load vehicle's sensor suite.
pub const LOAD_SENSOR: FmuSpec = FmuSpec {
    xml: files::LOAD_SENSOR,
    model: &load_sensor_description::MODEL,
    library: "libquadload_load_sensor.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: Params::NAME,
};
/// `QuadrotorSensor.fmu`: the plain quadrotor's sensor suite.
pub const QUADROTOR_SENSOR: FmuSpec = FmuSpec {
    xml: files::QUADROTOR_SENSOR,
    model: &quadrotor_sensor_description::MODEL,
    library: "libquadload_quadrotor_sensor.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: QuadrotorParams::NAME,
};
/// `QuadLoadEstimator.fmu`: the load vehicle's state estimator.
pub const LOAD_ESTIMATOR: FmuSpec = FmuSpec {
    xml: files::LOAD_ESTIMATOR,
    model: &load_estimator_description::MODEL,
    library: "libquadload_load_estimator.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: Params::NAME,
};
/// `QuadrotorEstimator.fmu`: the plain quadrotor's state estimator.
pub const QUADROTOR_ESTIMATOR: FmuSpec = FmuSpec {
    xml: files::QUADROTOR_ESTIMATOR,
    model: &quadrotor_estimator_description::MODEL,
    library: "libquadload_quadrotor_estimator.so",
    takes_reference: false,
    takes_corridor: false,
    vehicle: QuadrotorParams::NAME,
};

/// Every FMU of the project.
pub const ALL: [FmuSpec; 10] = [
    PLANT,
    QUADROTOR,
    LQR,
    MPC,
    QUADROTOR_LQR,
    QUADROTOR_MPC,
    LOAD_SENSOR,
    QUADROTOR_SENSOR,
    LOAD_ESTIMATOR,
    QUADROTOR_ESTIMATOR,
];

/// Where to look for the compiled libraries: `--lib-dir`, `QUADLOAD_LIB_DIR`, then the folder
/// of the running executable (cargo puts the workspace's cdylibs next to its binaries).
pub fn library_search_dirs(explicit: Option<&Path>) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(d) = explicit {
        dirs.push(d.to_path_buf());
        return dirs;
    }
    if let Some(d) = std::env::var_os("QUADLOAD_LIB_DIR") {
        dirs.push(PathBuf::from(d));
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe.parent() {
            dirs.push(dir.to_path_buf());
            // Test binaries live in target/<profile>/deps.
            if let Some(up) = dir.parent() {
                dirs.push(up.to_path_buf());
            }
        }
    }
    dirs
}

pub(crate) fn find_library(name: &str, dirs: &[PathBuf]) -> Result<PathBuf, ExperimentError> {
    for dir in dirs {
        let path = dir.join(name);
        if path.is_file() {
            check_shared_object(&path)?;
            return Ok(path);
        }
    }
    let searched: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    Err(ExperimentError::MissingLibrary {
        library: name.to_string(),
        searched: searched.join(", "),
    })
}

/// Refuses a file that is not an ELF shared object of this machine's class and byte order
/// (`quadload fmu --lib-dir` must not package whatever carries the library's name): a host
/// would only find out when loading the FMU.
fn check_shared_object(path: &Path) -> Result<(), ExperimentError> {
    let not = |why: &str| ExperimentError::NotALibrary {
        path: path.to_path_buf(),
        why: why.to_string(),
    };
    let mut header = [0u8; 20];
    let mut file = std::fs::File::open(path).map_err(|e| ExperimentError::io(path, e))?;
    std::io::Read::read_exact(&mut file, &mut header)
        .map_err(|_| not("shorter than an ELF header"))?;
    if &header[..4] != b"\x7fELF" {
        return Err(not("no ELF magic number"));
    }
    let class = if cfg!(target_pointer_width = "64") {
        2
    } else {
        1
    };
    let data = if cfg!(target_endian = "little") { 1 } else { 2 };
    if header[4] != class || header[5] != data {
        return Err(not("an ELF file of another word size or byte order"));
    }
    let e_type = if data == 1 {
        u16::from_le_bytes([header[16], header[17]])
    } else {
        u16::from_be_bytes([header[16], header[17]])
    };
    // ET_DYN: a shared object (ET_EXEC would be a program, ET_REL an object file).
    if e_type != 3 {
        return Err(not("an ELF file that is not a shared object"));
    }
    Ok(())
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `documentation/index.html`: the variables with their units, causality and start values.
pub fn documentation_html(md: &ModelInfo) -> String {
    let mut h = String::new();
    let title = html_escape(&md.model_name);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\
         <style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:.25em .6em;text-align:left}}th{{background:#eee}}</style></head><body>\n\
         <h1>{title}</h1>\n<p>{}</p>\n<p>FMI 2.0 Co-Simulation, model identifier <code>{}</code>, GUID <code>{}</code>, version {}.</p>\n",
        html_escape(&md.description),
        html_escape(&md.model_identifier),
        html_escape(&md.guid),
        html_escape(&md.version),
    );
    if let (Some(stop), Some(step)) = (md.default_stop_time, md.default_step_size) {
        let _ = writeln!(
            h,
            "<p>Default experiment: stop time {stop} s, communication step {step} s.</p>"
        );
    }
    h.push_str(
        "<h2>Variables</h2>\n<table><tr><th>name</th><th>causality</th><th>variability</th><th>type</th>\
         <th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n",
    );
    for v in md.variables.iter() {
        let start = match &v.start {
            Start::None => String::new(),
            Start::Real(x) => x.to_string(),
            Start::Integer(x) => x.to_string(),
            Start::Boolean(x) => x.to_string(),
            Start::String(s) => format!("\"{s}\""),
        };
        let opt = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&v.name),
            v.causality,
            v.variability,
            v.value_type,
            html_escape(v.unit.as_deref().unwrap_or("")),
            html_escape(&start),
            opt(v.min),
            opt(v.max),
            html_escape(&v.description),
        );
    }
    h.push_str("</table>\n<p>Outputs with initial=\"exact\" take their start values as the initial state.</p>\n</body></html>\n");
    h
}

/// Writes `<out>/<modelIdentifier>.fmu`. `resources` are extra files placed under
/// `resources/` (name inside the folder, content).
pub fn write_fmu(
    spec: &FmuSpec,
    lib_dirs: &[PathBuf],
    out: &Path,
    resources: &[(String, Vec<u8>)],
) -> Result<PathBuf, ExperimentError> {
    let md = spec.model;
    let lib = find_library(spec.library, lib_dirs)?;
    let binary = std::fs::read(&lib).map_err(|e| ExperimentError::io(&lib, e))?;
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
    let target = out.join(format!("{}.fmu", md.model_identifier));
    // Write to a temporary name first, so that a failure never leaves a valid-looking FMU.
    let partial = out.join(format!(".{}.fmu.partial", md.model_identifier));
    let result = (|| -> Result<(), ExperimentError> {
        let file = File::create(&partial).map_err(|e| ExperimentError::io(&partial, e))?;
        let mut zip = zip::ZipWriter::new(file);
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        let err = |e: zip::result::ZipError| ExperimentError::io(&partial, e);
        let ioerr = |e: std::io::Error| ExperimentError::io(&partial, e);
        zip.start_file("modelDescription.xml", opts).map_err(err)?;
        zip.write_all(spec.xml.as_bytes()).map_err(ioerr)?;
        zip.add_directory("binaries/", opts).map_err(err)?;
        zip.add_directory("binaries/linux64/", opts).map_err(err)?;
        zip.start_file(
            format!("binaries/linux64/{}.so", md.model_identifier),
            opts.unix_permissions(0o755),
        )
        .map_err(err)?;
        zip.write_all(&binary).map_err(ioerr)?;
        zip.add_directory("documentation/", opts).map_err(err)?;
        zip.start_file("documentation/index.html", opts)
            .map_err(err)?;
        zip.write_all(documentation_html(md).as_bytes())
            .map_err(ioerr)?;
        zip.add_directory("resources/", opts).map_err(err)?;
        for (name, content) in resources {
            zip.start_file(format!("resources/{name}"), opts)
                .map_err(err)?;
            zip.write_all(content).map_err(ioerr)?;
        }
        zip.finish().map_err(err)?;
        Ok(())
    })();
    commit_partial(result, &partial, target)
}

/// Renames a file written under a temporary name into place when writing it succeeded, and
/// removes it otherwise: a failure never leaves a valid-looking archive behind.
pub(crate) fn commit_partial(
    written: Result<(), ExperimentError>,
    partial: &Path,
    target: PathBuf,
) -> Result<PathBuf, ExperimentError> {
    match written {
        Ok(()) => {
            std::fs::rename(partial, &target).map_err(|e| ExperimentError::io(&target, e))?;
            Ok(target)
        }
        Err(e) => {
            let _ = std::fs::remove_file(partial);
            Err(e)
        }
    }
}

/// Every FMU of the project into `out`, each with the files `resources` gives it to place
/// under `resources/` (the controllers' reference table, the MPC's corridor:
/// `closed_loop::ReferenceTable::resources`).
pub fn write_all(
    lib_dirs: &[PathBuf],
    out: &Path,
    resources: impl Fn(&FmuSpec) -> Vec<(String, Vec<u8>)>,
) -> Result<Vec<PathBuf>, ExperimentError> {
    ALL.iter()
        .map(|spec| write_fmu(spec, lib_dirs, out, &resources(spec)))
        .collect()
}
