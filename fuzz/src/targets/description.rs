//! `model-description` and `fmu-description`: the two readers of `modelDescription.xml`.
//!
//! - ours (`quadload_model_description::parse`, which the FMU crates' build scripts run),
//!   then the Rust code generation from the parsed description and its lookups;
//! - the master's, for any FMU it is given (`quadload_master::fmu::Fmu::open`: the root
//!   attribute scan, the tolerant rewrite, the `fmi` crate's schema parse, the variables with
//!   the standard's defaults): the XML is packed, stored, as the only entry of an FMU
//!   archive, so an accepted description ends at the missing binary.
//!
//! What must hold: an accepted description has unique variable names and unique value
//! references per type, every variable is found by its name and by its type and reference;
//! the master refuses with a message, never a panic.

use std::cell::RefCell;
use std::io::Write;

use quadload_master::fmu::Fmu;
use quadload_master::MasterError;
use quadload_model_description::{codegen, parse};

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

const XML_TOKENS: &[&str] = &[
    "<fmiModelDescription",
    "</fmiModelDescription>",
    "<CoSimulation",
    "</CoSimulation>",
    "<ModelVariables>",
    "</ModelVariables>",
    "<ScalarVariable",
    "</ScalarVariable>",
    "<Real",
    "<Integer",
    "<Boolean",
    "<String",
    "<Enumeration",
    "<UnitDefinitions>",
    "<Unit",
    "<BaseUnit",
    "<LogCategories>",
    "<Category",
    "<DefaultExperiment",
    "<ModelStructure>",
    "</ModelStructure>",
    "<Outputs>",
    "<Derivatives>",
    "<InitialUnknowns>",
    "<Unknown",
    "<VendorAnnotations>",
    "<Tool",
    "<Annotations>",
    "</Annotations>",
    "<TypeDefinitions>",
    "<SimpleType",
    "<Item",
    "<SourceFiles>",
    "<File",
    " fmiVersion=\"2.0\"",
    " fmiVersion=",
    " modelName=",
    " guid=",
    " description=",
    " version=",
    " modelIdentifier=",
    " canGetAndSetFMUstate=\"true\"",
    " canSerializeFMUstate=\"true\"",
    " canHandleVariableCommunicationStepSize=\"true\"",
    " valueReference=",
    " causality=",
    " variability=",
    " initial=",
    " start=",
    " min=",
    " max=",
    " unit=",
    " derivative=",
    " index=",
    " dependencies=",
    " declaredType=",
    " stopTime=",
    " tolerance=",
    " stepSize=",
    " startTime=",
    " name=",
    "\"parameter\"",
    "\"calculatedParameter\"",
    "\"input\"",
    "\"output\"",
    "\"local\"",
    "\"independent\"",
    "\"constant\"",
    "\"fixed\"",
    "\"tunable\"",
    "\"discrete\"",
    "\"continuous\"",
    "\"exact\"",
    "\"approx\"",
    "\"calculated\"",
    "<",
    ">",
    "</",
    "/>",
    "=\"",
    "\"",
    "'",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "&amp;",
    "&lt;",
    "&#x41;",
    "&#0;",
    "&#xFFFFFFFF;",
    "&e;",
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>",
    "<!DOCTYPE fmiModelDescription [<!ENTITY e \"eeeeeeeeee\">]>",
    " xmlns:xsi=\"x\"",
    " canHandleMultipleSetPerTimeInstant=\"true\"",
    "<a:b",
    " a:b=\"1\"",
];

pub const OURS: Target = Target {
    name: "model-description",
    about: "the project's modelDescription.xml parser (run by the FMU build scripts), then the generated Rust module and the variable lookups",
    format: Format::Text,
    dictionary: XML_TOKENS,
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_ours,
};

pub const MASTER: Target = Target {
    name: "fmu-description",
    about: "the master's reading of a foreign FMU's modelDescription.xml (Fmu::open on an archive holding it: attribute scan, tolerant rewrite, the fmi crate's parse, variable defaults)",
    format: Format::Text,
    dictionary: XML_TOKENS,
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_master,
};

fn run_ours(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let info = match parse(&text) {
        Ok(info) => info,
        Err(error) => return Outcome::refused(error.to_string()),
    };
    for (i, v) in info.variables.iter().enumerate() {
        assert!(
            info.variables[..i].iter().all(|w| w.name != v.name),
            "variable {} declared twice accepted",
            v.name
        );
        let by_reference = info
            .variable(v.value_type, v.value_reference)
            .expect("found by type and value reference");
        assert_eq!(
            by_reference.name, v.name,
            "value reference used twice accepted"
        );
        assert!(info.variable_by_name(&v.name).is_some(), "found by name");
    }
    // What the FMU crates' build scripts do next; a refusal is an error, never a panic.
    let _ = codegen::rust_module(&info, "fuzz.xml");
    Outcome::Accepted
}

thread_local! {
    /// One folder per thread for the FMU archives this target writes.
    static WORK_DIR: RefCell<Option<tempfile::TempDir>> = const { RefCell::new(None) };
}

fn run_master(bytes: &[u8]) -> Outcome {
    let archive = archive_with_description(bytes);
    WORK_DIR.with(|dir| {
        let mut dir = dir.borrow_mut();
        let dir = dir.get_or_insert_with(|| {
            tempfile::Builder::new()
                .prefix("quadload-fuzz-fmu")
                .tempdir()
                .expect("a temporary folder")
        });
        let path = dir.path().join("Fuzz.fmu");
        std::fs::write(&path, &archive).expect("the archive is written");
        match Fmu::open(&path) {
            // The archive has no binary: reaching that check means the description was read.
            Err(MasterError::Binary { .. }) | Ok(_) => Outcome::Accepted,
            Err(error) => Outcome::refused(error.to_string()),
        }
    })
}

/// A zip archive with `modelDescription.xml` = `bytes` (stored) and nothing else.
fn archive_with_description(bytes: &[u8]) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", options)
        .expect("an entry in memory");
    zip.write_all(bytes).expect("written to memory");
    zip.finish().expect("finished in memory").into_inner()
}
