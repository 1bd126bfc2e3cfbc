//! Writes a plain quadrotor's reference table (`time,y,z,phi,dy,dz,dphi,F1,F2`) flown by the
//! pilot of `quadload_control::pilot`: from hover at (0, 1) m to hover at (1.5, 2) m in 3 s,
//! then 3 s of holding. `scripts/test.sh` embeds it in the quadrotor's controller FMUs, whose
//! tests need a reference of that vehicle that no planner has to make.
//!
//! ```sh
//! cargo run --release -p quadload-control --example pilot_reference -- target/pilot/reference.csv
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use quadload_control::pilot::pilot_reference;
use quadload_physics::quadrotor::QuadrotorParams;

/// The pilot's state weights: positions first, as the trackers' defaults weigh them.
const Q: [f64; 6] = [10.0, 10.0, 1.0, 1.0, 1.0, 0.5];

fn main() -> ExitCode {
    let Some(out) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: pilot_reference OUT.csv");
        return ExitCode::FAILURE;
    };
    let vehicle = QuadrotorParams::default();
    let written = pilot_reference(&vehicle, [0.0, 1.0], [1.5, 2.0], 3.0, Q)
        .map_err(|e| e.to_string())
        .and_then(|reference| {
            if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            std::fs::write(&out, reference.to_csv(&vehicle))
                .map_err(|e| format!("{}: {e}", out.display()))
        });
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pilot_reference: {e}");
            ExitCode::FAILURE
        }
    }
}
