//! The FMI 3.0 archives of the project's FMUs, beside the FMI 2.0 ones of [`crate::package`].
//!
//! FMI 3.0 allows one `modelDescription.xml` per archive, whose `fmiVersion` is "3.0" (FMI 3.0,
//! 2.5: the archive's root holds exactly one description), so one archive cannot hold both
//! versions: each FMU ships twice, `OUT/<id>.fmu` (FMI 2.0) and `OUT/fmi3/<id>.fmu`
//! ([`FOLDER`], FMI 3.0), with the same file name so that hosts and SSP files refer to the
//! unit by its model identifier in either version.
//!
//! An FMI 3.0 archive holds: `modelDescription.xml`, derived from the hand-written FMI 2.0
//! one by `quadload_model_description::fmi3::fmi3_xml` (the same derivation the FMU's build
//! script compiles into its library as `XML3`); `binaries/x86_64-linux/<id>.so`, the *same*
//! shared library as the FMI 2.0 archive's (it exports the fmi2* and the fmi3* functions);
//! `documentation/index.html`; and the same `resources/` as the FMI 2.0 archive.
//!
//! What must hold: an FMU of [`crate::package::ALL`] (or any [`FmuSpec`] added there later:
//! the sensors and estimators) needs nothing here to ship as FMI 3.0 but its library's
//! `export_fmi3!` line; a failure never leaves a valid-looking archive behind.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use quadload_model_description::fmi3::fmi3_xml;
use zip::write::SimpleFileOptions;

use crate::error::ExperimentError;
use crate::package::{self, FmuSpec};

/// The subfolder of the packaging folder that holds the FMI 3.0 archives.
pub const FOLDER: &str = "fmi3";

/// The platform folder of FMI 3.0 (`binaries/<arch>-<os>/`, FMI 3.0 2.5.1.1).
pub const PLATFORM: &str = "x86_64-linux";

/// The FMI 3.0 model description of `spec`.
pub fn model_description(spec: &FmuSpec) -> Result<String, ExperimentError> {
    fmi3_xml(spec.xml).map_err(|e| ExperimentError::ModelDescription {
        model: spec.model.model_identifier.to_string(),
        message: format!("no FMI 3.0 description: {e}"),
    })
}

/// Writes `<out>/<modelIdentifier>.fmu`, the FMI 3.0 archive of `spec`, with `resources`
/// under `resources/` (name inside the folder, content).
pub fn write_fmu3(
    spec: &FmuSpec,
    lib_dirs: &[PathBuf],
    out: &Path,
    resources: &[(String, Vec<u8>)],
) -> Result<PathBuf, ExperimentError> {
    let md = spec.model;
    let xml = model_description(spec)?;
    let lib = package::find_library(spec.library, lib_dirs)?;
    let binary = std::fs::read(&lib).map_err(|e| ExperimentError::io(&lib, e))?;
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
    let id = &md.model_identifier;
    let target = out.join(format!("{id}.fmu"));
    let partial = out.join(format!(".{id}.fmu.partial"));
    // The FMI 2.0 page lists the same variables; only its version line differs.
    let documentation = package::documentation_html(md).replacen(
        "FMI 2.0 Co-Simulation,",
        "FMI 3.0 (value references: those of modelDescription.xml),",
        1,
    );
    let written = (|| -> Result<(), ExperimentError> {
        let file = File::create(&partial).map_err(|e| ExperimentError::io(&partial, e))?;
        let mut zip = zip::ZipWriter::new(file);
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        let err = |e: zip::result::ZipError| ExperimentError::io(&partial, e);
        let ioerr = |e: std::io::Error| ExperimentError::io(&partial, e);
        zip.add_directory("resources/", opts).map_err(err)?;
        let mut entry = |name: &str, bytes: &[u8], opts: SimpleFileOptions| {
            zip.start_file(name, opts).map_err(err)?;
            zip.write_all(bytes).map_err(ioerr)
        };
        entry("modelDescription.xml", xml.as_bytes(), opts)?;
        entry(
            &format!("binaries/{PLATFORM}/{id}.so"),
            &binary,
            opts.unix_permissions(0o755),
        )?;
        entry("documentation/index.html", documentation.as_bytes(), opts)?;
        for (name, content) in resources {
            entry(&format!("resources/{name}"), content, opts)?;
        }
        zip.finish().map_err(err)?;
        Ok(())
    })();
    package::commit_partial(written, &partial, target)
}

/// Every FMU of the project as FMI 3.0 into `out` (the caller's `<folder>/fmi3`), with the
/// same resources as its FMI 2.0 archive.
pub fn write_all3(
    lib_dirs: &[PathBuf],
    out: &Path,
    resources: impl Fn(&FmuSpec) -> Vec<(String, Vec<u8>)>,
) -> Result<Vec<PathBuf>, ExperimentError> {
    package::ALL
        .iter()
        .map(|spec| write_fmu3(spec, lib_dirs, out, &resources(spec)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The archive's description is the one the library was built with (the build script's
    /// `XML3`): one derivation, from one source.
    #[test]
    fn the_packaged_description_is_the_one_compiled_into_the_library() {
        use quadload_fmu_controller::{lqr_description, quadrotor_mpc_description};
        use quadload_plant::model_description as plant;
        for (spec, built) in [
            (&package::PLANT, plant::XML3),
            (&package::LQR, lqr_description::XML3),
            (&package::QUADROTOR_MPC, quadrotor_mpc_description::XML3),
        ] {
            assert_eq!(model_description(spec).unwrap(), built);
        }
        assert!(plant::XML3.contains("<ModelExchange") && plant::XML3.contains("<CoSimulation"));
    }
}
