//! `quadload sweep --dask ADDRESS`: the runs flown on a dask.distributed cluster.
//!
//! dask's client is Python, so the command hands the work to the Python package's driver
//! (`python -m quadload.dask_sweep`, the same code as `quadload.sweep(..., client=...)`):
//! it gets the sweep's [`super::bundle`] (`OUT/bundle.zip`), sends it to every worker once,
//! maps chunks of run indices over them (each worker unpacks the bundle once and keeps its
//! FMUs instantiated), and writes every chunk's encoded outcomes to `OUT/records.bin`, each
//! preceded by its length (8 bytes, little-endian). The rows are then checked and written
//! here exactly as a local sweep's.
//!
//! What must hold: the driver's failure (no Python, no package, no scheduler) is an error
//! naming `--dask` and what is needed; records that do not add up to every run once are
//! refused ([`super::bundle::collect`]).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::ExperimentError;
use crate::sweep::bundle;
use crate::sweep::execute::RunOutcome;
use crate::sweep::Campaign;

/// The Python that has the quadload package: `QUADLOAD_PYTHON`, else `.venv/bin/python`
/// in the working folder (where scripts/setup.sh installs it), else `python3`.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("QUADLOAD_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(".venv/bin/python");
    if venv.is_file() {
        return venv.to_path_buf();
    }
    PathBuf::from("python3")
}

/// Splits `OUT/records.bin` into its records.
fn split_records(bytes: &[u8]) -> Option<Vec<&[u8]>> {
    let mut records = Vec::new();
    let mut rest = bytes;
    while !rest.is_empty() {
        let (len, tail) = rest.split_at_checked(8)?;
        let len = usize::try_from(u64::from_le_bytes(len.try_into().ok()?)).ok()?;
        let (record, tail) = tail.split_at_checked(len)?;
        records.push(record);
        rest = tail;
    }
    Some(records)
}

pub fn fly(
    campaign: &Campaign,
    address: &str,
    chunk: Option<usize>,
    quiet: bool,
) -> Result<Vec<RunOutcome>, ExperimentError> {
    let bundle_path = campaign.out.join("bundle.zip");
    let records_path = campaign.out.join("records.bin");
    std::fs::write(&bundle_path, campaign.bundle()?)
        .map_err(|e| ExperimentError::io(&bundle_path, e))?;
    let _ = std::fs::remove_file(&records_path);
    let python = python();
    let mut command = Command::new(&python);
    command
        .args([
            "-m",
            "quadload.dask_sweep",
            "--scheduler",
            address,
            "--bundle",
        ])
        .arg(&bundle_path)
        .arg("--records")
        .arg(&records_path)
        .args(["--runs", &campaign.runs.len().to_string()]);
    if let Some(chunk) = chunk {
        command.args(["--chunk", &chunk.to_string()]);
    }
    if quiet {
        command.arg("--quiet");
    }
    let needed = "the quadload Python package with dask.distributed (installed into .venv by \
                  scripts/setup.sh; QUADLOAD_PYTHON names another Python)";
    let status = command.status().map_err(|e| ExperimentError::BadOption {
        option: "--dask",
        value: address.to_string(),
        expected: format!("needs {needed}: could not start {}: {e}", python.display()),
    })?;
    if !status.success() {
        // The driver printed its reason just above (its stderr is ours).
        let cause = if status.code() == Some(2) {
            "a dask scheduler that answers at this address".to_string()
        } else {
            format!("{needed}, and runs the driver to its end")
        };
        return Err(ExperimentError::BadOption {
            option: "--dask",
            value: address.to_string(),
            expected: format!(
                "needs {cause}: {} -m quadload.dask_sweep failed ({status}; its message above)",
                python.display()
            ),
        });
    }
    let bytes = std::fs::read(&records_path).map_err(|e| ExperimentError::io(&records_path, e))?;
    let records = split_records(&bytes).ok_or_else(|| ExperimentError::BadField {
        path: records_path.clone(),
        field: "(records)".into(),
        expected: "length-prefixed records of runs".into(),
    })?;
    let rows = bundle::collect(&campaign.runs, &records)?;
    let _ = std::fs::remove_file(&records_path);
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::split_records;

    #[test]
    fn records_split_at_their_lengths_and_truncation_is_refused() {
        let mut bytes = Vec::new();
        for record in [&b"abc"[..], b"", b"hello"] {
            bytes.extend((record.len() as u64).to_le_bytes());
            bytes.extend(record);
        }
        let split = split_records(&bytes).expect("well-formed records");
        assert_eq!(split, vec![&b"abc"[..], b"", b"hello"]);
        assert!(split_records(&bytes[..bytes.len() - 1]).is_none());
        assert!(split_records(&bytes[..5]).is_none());
        assert_eq!(split_records(&[]), Some(vec![]));
    }
}
