//! `quadload view RESULT [--out page.html]`: a flight's result as the interactive viewer
//! page (`quadload-viewer`): one self-contained HTML file, no network.
//!
//! RESULT is a flight's CSV as the project's master writes it (`quadload simulate` of a
//! closed loop's `.ssp`, the demo's `NAME/runs/*.csv`); its reference, corridor and scenario
//! are found beside it (`quadload_viewer::files`) or given. Without `--out` the page is
//! written next to the result as `RESULT.html`. Errors name the file and what was expected,
//! and exit non-zero.

use std::path::PathBuf;
use std::process::ExitCode;

use quadload_viewer::assemble::PanelRequest;
use quadload_viewer::files::{read_flight, FlightFiles};
use quadload_viewer::{Page, ViewerError};

/// Arguments of `quadload view`.
#[derive(clap::Args, Debug, Clone)]
pub struct ViewArgs {
    /// The flight's CSV (a result of the project's master).
    pub result: PathBuf,
    /// The page to write (default: RESULT with the extension .html).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The reference the flight tracked (default: found beside the result).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// The planner's corridor (default: corridor.csv beside the reference, if there).
    #[arg(long)]
    pub corridor: Option<PathBuf>,
    /// Draw no corridor even when one is found.
    #[arg(long, conflicts_with = "corridor")]
    pub no_corridor: bool,
    /// The scenario .toml (default: the one the plan.json beside the reference was planned
    /// for, found by its hash under --scenarios-dir).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Where scenarios are looked for.
    #[arg(long, default_value = "scenarios")]
    pub scenarios_dir: PathBuf,
    /// The page's title (default: from the run record, or the scenario and the file name).
    #[arg(long)]
    pub title: Option<String>,
    /// The controller's rotor limits F_MIN,F_MAX (default: the run record's, else the
    /// scenario's bounds).
    #[arg(long, value_name = "F_MIN,F_MAX")]
    pub thrust_limits: Option<String>,
    /// One more plot of recorded columns, as TITLE=COLUMN[,COLUMN...] (repeatable), e.g.
    /// "pitch=controller.phi_Q,plant.phi_Q".
    #[arg(long = "panel", value_name = "TITLE=COLUMNS")]
    pub panels: Vec<String>,
}

fn panel(spec: &str) -> Result<PanelRequest, ViewerError> {
    let bad = || ViewerError::BadOption {
        option: "--panel",
        value: spec.to_string(),
        expected: "TITLE=COLUMN[,COLUMN...], e.g. \"pitch=controller.phi_Q,plant.phi_Q\"".into(),
    };
    let (title, columns) = spec.split_once('=').ok_or_else(bad)?;
    let columns: Vec<String> = columns.split(',').map(|c| c.trim().to_string()).collect();
    if title.trim().is_empty() || columns.iter().any(String::is_empty) {
        return Err(bad());
    }
    Ok(PanelRequest {
        title: title.trim().to_string(),
        columns,
    })
}

fn limits(spec: &str) -> Result<(f64, f64), ViewerError> {
    let parsed = spec.split_once(',').and_then(|(a, b)| {
        let (lo, hi) = (a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?);
        (lo.is_finite() && hi.is_finite() && lo < hi).then_some((lo, hi))
    });
    parsed.ok_or_else(|| ViewerError::BadOption {
        option: "--thrust-limits",
        value: spec.to_string(),
        expected: "F_MIN,F_MAX, two finite numbers with F_MIN < F_MAX (N)".into(),
    })
}

/// Writes the page; returns its path and size.
pub fn run(args: &ViewArgs) -> Result<(PathBuf, u64), ViewerError> {
    let files = FlightFiles {
        result: args.result.clone(),
        reference: args.reference.clone(),
        corridor: args.corridor.clone(),
        no_corridor: args.no_corridor,
        scenario: args.scenario.clone(),
        scenarios_dir: args.scenarios_dir.clone(),
        title: args.title.clone(),
        thrust_limits: args.thrust_limits.as_deref().map(limits).transpose()?,
        extra_panels: args
            .panels
            .iter()
            .map(|p| panel(p))
            .collect::<Result<_, _>>()?,
    };
    let opened = read_flight(&files)?;
    for warning in &opened.warnings {
        eprintln!("quadload view: warning: {warning}");
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.result.with_extension("html"));
    let page = Page {
        title: opened.flight.title.clone(),
        flights: vec![opened.flight],
    };
    let bytes = quadload_viewer::page::write(&page, &out)?;
    Ok((out, bytes))
}

/// `quadload view` as the binary runs it: the page written, or the error and a failure.
pub fn main(args: &ViewArgs) -> ExitCode {
    match run(args) {
        Ok((out, bytes)) => {
            println!("wrote {} ({bytes} bytes)", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("quadload: error: {e}");
            ExitCode::FAILURE
        }
    }
}
