//! Writing a wired loop as SSP 1.0 (or 2.0, over the FMI 3.0 archives): `SystemStructure.ssd`
//! (one component per part, its connectors and inline parameter values, the connections in
//! stepping order, the DefaultExperiment) and the `.ssp` archive holding it with the parts'
//! FMUs.
//!
//! What must hold: the SSP 1.0 SSD validates against the SSP 1.0 schema that fmpy ships, and
//! `fmpy.ssp.simulation.simulate_ssp` runs the package unchanged; an SSP 2.0 one differs only
//! in its version and its FMI 3.0 type names (`Float64`, `Int32`), and our master flies it
//! as the SSP 1.0 one (`cli/tests/ssp_versions.rs`); the communication step is
//! recorded where SSP 1.0 allows it, an annotation of the DefaultExperiment that the master
//! reads (`quadload_master::ssd::EXPERIMENT_ANNOTATION`).

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use quadload_master::ssd::EXPERIMENT_ANNOTATION;
use quadload_master::ssd_write::SspVersion;
use quadload_model_description::ValueType;
use zip::write::SimpleFileOptions;

use super::variant::Bound;
use super::wiring::{Connector, LoopSpec, Wiring};
use crate::error::ExperimentError;

/// What an SSD says beyond the loop: its names and its experiment.
pub struct SystemInfo<'a> {
    /// The system structure's name (`QuadLoadLqr`).
    pub name: &'a str,
    /// The system's description (`QuadLoadPlant tracked by LqrTracker`).
    pub description: String,
    pub start: f64,
    pub stop: f64,
    /// The communication step (s).
    pub step: f64,
    pub version: SspVersion,
}

/// The connector's and the parameter value's type element of `value_type` in `version`.
fn type_name(value_type: ValueType, version: SspVersion) -> &'static str {
    match (version, value_type) {
        (SspVersion::V1, ValueType::Real) => "Real",
        (SspVersion::V1, ValueType::Integer) => "Integer",
        (SspVersion::V2, ValueType::Real) => "Float64",
        (SspVersion::V2, ValueType::Integer) => "Int32",
        (_, ValueType::Boolean) => "Boolean",
        (_, ValueType::String) => "String",
    }
}

/// The text of `SystemStructure.ssd` of `spec` wired as `wiring`, each part's parameter
/// values in `bindings` (in the parts' order).
pub fn system_structure(
    spec: &LoopSpec,
    wiring: &Wiring,
    bindings: &[Vec<(String, Bound)>],
    info: &SystemInfo<'_>,
) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"{}\" name=\"{}\" generationTool=\"quadload ssp\">",
        info.version.text(),
        info.name
    );
    let _ = writeln!(
        s,
        "  <ssd:System name=\"closed_loop\" description=\"{}\">\n    <ssd:Elements>",
        info.description
    );
    for (p, part) in spec.parts.iter().enumerate() {
        let _ = writeln!(
            s,
            "    <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">",
            part.role.component(),
            part.fmu.model.model_identifier
        );
        s.push_str(&connectors_xml(&wiring.connectors[p], info.version));
        if let Some(values) = bindings.get(p).filter(|v| !v.is_empty()) {
            s.push_str(&binding_xml(part.role.component(), values, info.version));
        }
        s.push_str("    </ssd:Component>\n");
    }
    s.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for w in &wiring.connections {
        let _ = writeln!(
            s,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            spec.parts[w.from.0].role.component(),
            w.from.1,
            spec.parts[w.to.0].role.component(),
            w.to.1
        );
    }
    s.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    let (start, stop, step) = (info.start, info.stop, info.step);
    let _ = writeln!(
        s,
        "  <ssd:DefaultExperiment startTime=\"{start:?}\" stopTime=\"{stop:?}\">\n    \
         <ssd:Annotations>\n      <ssc:Annotation type=\"{EXPERIMENT_ANNOTATION}\">\n        \
         <quadload:FixedStepMaster xmlns:quadload=\"urn:quadload:ssp\" stepSize=\"{step:?}\"/>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>"
    );
    s.push_str("</ssd:SystemStructureDescription>\n");
    s
}

fn connectors_xml(list: &[Connector], version: SspVersion) -> String {
    let mut s = String::from("      <ssd:Connectors>\n");
    for c in list {
        let _ = writeln!(
            s,
            "        <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}/></ssd:Connector>",
            c.name,
            c.kind,
            type_name(c.value_type, version)
        );
    }
    s.push_str("      </ssd:Connectors>\n");
    s
}

/// One `ssd:ParameterBinding` with inline values.
fn binding_xml(set_name: &str, values: &[(String, Bound)], version: SspVersion) -> String {
    let mut s = String::new();
    s.push_str("      <ssd:ParameterBindings>\n        <ssd:ParameterBinding>\n          <ssd:ParameterValues>\n");
    let _ = writeln!(
        s,
        "            <ssv:ParameterSet version=\"1.0\" name=\"{set_name}\">\n              <ssv:Parameters>"
    );
    for (name, value) in values {
        let (value_type, text) = match value {
            Bound::Real(v) => (ValueType::Real, format!("{v:?}")),
            Bound::Integer(v) => (ValueType::Integer, v.to_string()),
            Bound::Boolean(v) => (ValueType::Boolean, v.to_string()),
        };
        let kind = type_name(value_type, version);
        let _ = writeln!(
            s,
            "                <ssv:Parameter name=\"{name}\"><ssv:{kind} value=\"{text}\"/></ssv:Parameter>"
        );
    }
    s.push_str("              </ssv:Parameters>\n            </ssv:ParameterSet>\n          </ssd:ParameterValues>\n        </ssd:ParameterBinding>\n      </ssd:ParameterBindings>\n");
    s
}

/// Writes the `.ssp` archive at `path`: the SSD, and each FMU under `resources/`.
pub fn write_archive(path: &Path, ssd: &str, fmus: &[&Path]) -> Result<(), ExperimentError> {
    let file = std::fs::File::create(path).map_err(|e| ExperimentError::io(path, e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let err = |e: zip::result::ZipError| ExperimentError::io(path, e);
    let ioerr = |e: std::io::Error| ExperimentError::io(path, e);
    zip.start_file("SystemStructure.ssd", opts).map_err(err)?;
    zip.write_all(ssd.as_bytes()).map_err(ioerr)?;
    zip.add_directory("resources/", opts).map_err(err)?;
    for fmu in fmus {
        let bytes = std::fs::read(fmu).map_err(|e| ExperimentError::io(fmu, e))?;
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
