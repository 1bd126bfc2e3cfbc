//! `quadload sweep SWEEP.toml --out DIR`: a robustness campaign
//! ([`quadload_experiment::sweep`]) on every core of this machine or on a dask cluster,
//! progress lines on stderr (`--quiet`: none).

use std::path::PathBuf;
use std::time::Instant;

use quadload_experiment::sweep::{Campaign, SweepOutput};

use crate::error::CliError;

/// Arguments of `quadload sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The sweep file (TOML; see `scenarios/sweeps/README.md`).
    pub sweep: PathBuf,
    /// Output folder: results.csv and .parquet, timings.csv and .parquet, summary.json,
    /// summary.md, figures/, the plan and the packages.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Folder with the compiled FMU libraries (default: target/release next to the binary).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Fly the runs on the dask.distributed cluster whose scheduler is at ADDRESS
    /// (`tcp://host:8786`) instead of this machine's cores: the Python package's driver
    /// (`python -m quadload.dask_sweep`, from `QUADLOAD_PYTHON`, else the `.venv` beside the
    /// working folder, else `python3`) hands the workers chunks of runs.
    #[arg(long, value_name = "ADDRESS")]
    pub dask: Option<String>,
    /// Runs per dask task (default: about four tasks per worker thread, at most 50 runs).
    #[arg(long, requires = "dask")]
    pub chunk: Option<usize>,
}

/// Runs the sweep of `args` and prints what it wrote.
pub fn run(args: &SweepArgs) -> Result<SweepOutput, CliError> {
    let t0 = Instant::now();
    if args.threads == Some(0) {
        return Err(CliError::bad_option("--threads", "0", "must be at least 1"));
    }
    if args.chunk == Some(0) {
        return Err(CliError::bad_option(
            "--chunk",
            "0",
            "must be at least 1 run",
        ));
    }
    let quiet = args.quiet;
    let progress = |line: &str| {
        if !quiet {
            eprintln!("sweep: {line}");
        }
    };
    let campaign = Campaign::prepare(&args.sweep, &args.out, args.lib_dir.as_deref(), &progress)?;
    let flying = Instant::now();
    let rows = match &args.dask {
        None => {
            let threads = args
                .threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            campaign.fly_here(threads, &progress)?
        }
        Some(address) => campaign.fly_on_dask(address, args.chunk, args.quiet)?,
    };
    let mut output = campaign.finish(rows, flying.elapsed().as_secs_f64())?;
    output.wall_seconds = t0.elapsed().as_secs_f64();
    for warning in &output.warnings {
        eprintln!("sweep: warning: {warning}");
    }
    println!("wrote {}", output.results_csv.display());
    println!(
        "wrote {}",
        output
            .results_csv
            .with_file_name("results.parquet")
            .display()
    );
    println!("wrote {}", output.summary_md.display());
    let ok = output.rows.iter().filter(|row| row.success).count();
    eprintln!(
        "sweep: {ok} of {} runs succeeded; wall time {:.2} s",
        output.rows.len(),
        output.wall_seconds
    );
    Ok(output)
}
