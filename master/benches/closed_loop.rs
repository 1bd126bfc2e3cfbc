//! The closed loop plant + LQR and plant + MPC as SSP packages (`quadload ssp`, the FMUs' own
//! limits and load mass) over 10 s of simulated time at a 10 ms communication step, Jacobi,
//! under this master: wall time of the whole run (open, extract, instantiate, step, free),
//! time inside FMU calls (fmi2Set*/fmi2DoStep/fmi2Get*) and master overhead per step (loop
//! time minus FMU time, per step). `bench/ssp_fmpy.py` times the same packages under fmpy's
//! `simulate_ssp`.
//!
//! ```sh
//! cargo bench -p quadload-master --bench closed_loop
//! ```
//!
//! The FMUs come from `QUADLOAD_FMU_DIR`'s build (or are built on demand, see
//! `quadload_tests::fmu_dir`); the packages are written with `target/release/quadload ssp`.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use quadload_master::system::{System, SystemOptions};

const STOP: f64 = 10.0;
const STEP: f64 = 0.01;
const RUNS: usize = 7;

fn reference() -> PathBuf {
    let root = quadload_tests::repo_root();
    for p in [
        "target/plan-window/reference.csv",
        "target/test-plan-window/reference.csv",
    ] {
        if root.join(p).is_file() {
            return root.join(p);
        }
    }
    panic!("no window plan: run scripts/test.sh (or quadload plan scenarios/window.toml --out target/plan-window)");
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    // Builds the workspace (and the FMUs) if QUADLOAD_FMU_DIR is not set.
    let _ = quadload_tests::fmu_dir();
    let quadload = quadload_tests::repo_root().join("target/release/quadload");
    let dir = tempfile::tempdir().unwrap();
    let reference = reference();
    println!(
        "closed loop over {STOP} s at {} ms (Jacobi), median of {RUNS} runs",
        STEP * 1e3
    );
    for controller in ["lqr", "mpc"] {
        let status = Command::new(&quadload)
            .args(["ssp", "--controller", controller, "--reference"])
            .arg(&reference)
            .arg("--out")
            .arg(dir.path())
            .stdout(std::process::Stdio::null())
            .status()
            .expect("cannot run target/release/quadload");
        assert!(status.success(), "quadload ssp failed");
        let ssp = dir.path().join(format!(
            "QuadLoad{}.ssp",
            if controller == "lqr" { "Lqr" } else { "Mpc" }
        ));
        let options = SystemOptions {
            stop_time: Some(STOP),
            step: Some(STEP),
            ..Default::default()
        };
        let mut wall = Vec::new();
        let mut open = Vec::new();
        let mut run = Vec::new();
        let mut loops = Vec::new();
        let mut fmus = Vec::new();
        let mut overheads = Vec::new();
        let mut inits = Vec::new();
        let mut steps = 0;
        for _ in 0..RUNS {
            // The whole run, no per-call timing.
            let t0 = Instant::now();
            let system = System::open(&ssp).unwrap();
            let t1 = Instant::now();
            let r = system.simulate(&options, &mut |_, _| {}).unwrap();
            let t2 = Instant::now();
            drop(system);
            wall.push(t0.elapsed());
            open.push(t1 - t0);
            run.push(t2 - t1);
            assert!(r.len() >= 1000);
            // The same run with every FMU call timed.
            let system = System::open(&ssp).unwrap();
            let (_, timing) = system.simulate_timed(&options).unwrap();
            steps = timing.steps;
            loops.push(timing.loop_time);
            fmus.push(timing.fmu_time);
            overheads.push(timing.overhead_per_step());
            inits.push(timing.init_time);
        }
        let ms = |v: Vec<Duration>| median(v).as_secs_f64() * 1e3;
        println!("plant + {controller}: {steps} steps");
        println!(
            "  wall {:.2} ms: open (unzip, parse, check) {:.2} ms, simulate {:.2} ms \
             (of which instantiate + initialize {:.2} ms), the rest freeing and removing the \
             extracted files",
            ms(wall),
            ms(open),
            ms(run),
            ms(inits)
        );
        println!(
            "  timed loop {:.2} ms, inside FMU calls {:.2} ms, master overhead {:.0} ns/step",
            ms(loops),
            ms(fmus),
            median(overheads).as_nanos() as f64
        );
    }
}
