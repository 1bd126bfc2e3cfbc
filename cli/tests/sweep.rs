//! `quadload sweep`: the sweep file's checks, the run design, and real sweeps of the window
//! plan through the binary: the same table with one thread and with two, each row equal to
//! the run flown alone in a fresh session, and a run whose FMU refuses its parameters kept
//! as a failed row while the runs after it in the same session are unchanged.

use std::path::{Path, PathBuf};
use std::process::Command;

use quadload_experiment::closed_loop::Controller;
use quadload_experiment::package::library_search_dirs;
use quadload_experiment::quiet;
use quadload_experiment::sweep::design::{runs, uniform};
use quadload_experiment::sweep::execute::execute;
use quadload_experiment::sweep::file::{Quantity, SweepFile};
use quadload_experiment::sweep::prepare;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

fn parse(text: &str) -> Result<SweepFile, String> {
    SweepFile::parse(text, &scenarios().join("sweeps/test.toml")).map_err(|e| e.to_string())
}

#[test]
fn a_bad_sweep_file_is_refused_naming_the_field() {
    let head = "scenario = \"../window.toml\"\n";
    for (body, field, expected) in [
        ("[grid]\nload_mass_factor = [1.0, -1.0]\n", "grid.load_mass_factor", "positive"),
        ("[grid]\nload_mass_factor = []\n", "grid.load_mass_factor", "at least one"),
        ("[random]\nruns = 3\nseed = 1\nstart_offset_y = [0.1, -0.1]\n", "random.start_offset_y", "low <= high"),
        ("[random]\nruns = 0\nseed = 1\nstart_offset_y = [0.0, 0.1]\n", "random.runs", "at least 1"),
        ("[random]\nruns = 2\nseed = 1\n", "random", "at least one range"),
        (
            "[grid]\nstart_offset_y = [0.0]\n[random]\nruns = 2\nseed = 1\nstart_offset_y = [0.0, 0.1]\n",
            "random.start_offset_y",
            "not both",
        ),
        ("controllers = [\"pid\"]\n", "controllers", "\"pid\""),
        ("estimation = [\"kalman\"]\n", "estimation", "\"kalman\""),
        ("estimation = []\n", "estimation", "at least one"),
        ("estimation = [\"truth\", \"truth\"]\n", "estimation", "once"),
        ("tracker_observer = 1\n", "(file)", "tracker_observer"),
        ("estimated_forces = \"yes\"\n", "(file)", "estimated_forces"),
        ("step = 0\n", "step", "(0, 1]"),
        ("[success]\ngoal_tolerance = -1\n", "success.goal_tolerance", ">= 0"),
        ("[grid]\nwind = [1.0]\n", "(file)", "wind"),
        ("[grid]\nnoise_level = [-0.5]\n", "grid.noise_level", "[0, 100]"),
        ("[grid]\ngust_amplitude = [1e3]\n", "grid.gust_amplitude", "100 N"),
        ("[grid]\ngust_time = [1.0]\n", "gust_time", "[gust] table"),
        ("[gust]\nbody = \"link\"\n", "gust.body", "\"link\""),
        ("[gust]\nduration = 0\n", "gust.duration", "(0, 100]"),
        ("[grid]\nnoise_level = [1.0]\n[noise]\nangle = -1\n", "noise.angle", ">= 0"),
        ("[noise]\nangle = 0.1\n", "noise", "a varied noise_level"),
        ("[noise]\nspeed = 1\n", "(file)", "speed"),
        ("[grid]\nload_mass_factor = [1.0]\nrotor_limit_factor = [1.0]\nstart_offset_y = [0.0]\n\
          [random]\nruns = 100000000\nseed = 1\nstart_offset_z = [0.0, 0.1]\n", "grid", "at most"),
    ] {
        let e = parse(&format!("{head}{body}")).err().unwrap_or_default();
        assert!(
            e.contains("test.toml") && e.contains(field) && e.contains(expected),
            "{body:?}: {e}"
        );
    }
    let e = parse("controllers = [\"lqr\"]\n").err().unwrap_or_default();
    assert!(e.contains("scenario"), "{e}");
}

#[test]
fn the_design_is_every_controller_grid_point_and_sample_with_samples_in_range() {
    let file = parse(
        "scenario = \"../window.toml\"\n[grid]\nload_mass_factor = [1.0, 1.2]\n\
         rotor_limit_factor = [1.0, 0.9, 0.8]\n[random]\nruns = 50\nseed = 3\n\
         start_offset_y = [-0.1, 0.2]\n",
    )
    .unwrap();
    let all = runs(&file);
    assert_eq!(all.len(), 2 * 2 * 3 * 50);
    for (i, r) in all.iter().enumerate() {
        assert_eq!(r.index, i);
        let y = r.value(Quantity::StartOffsetY);
        assert!((-0.1..0.2).contains(&y), "{y}");
        assert_eq!(r.value(Quantity::StartOffsetZ), 0.0);
        // Common random numbers: sample k has the same offset at every grid point.
        let k = r.sample.unwrap();
        assert_eq!(
            y,
            -0.1 + (0.2 - -0.1) * uniform(3, k, Quantity::StartOffsetY)
        );
    }
    assert_eq!(all[0].controller, Controller::Lqr);
    assert_eq!(all[300].controller, Controller::Mpc);
    // The samples spread over the range (not a constant, not clustered).
    let ys: Vec<f64> = all[..50]
        .iter()
        .map(|r| r.value(Quantity::StartOffsetY))
        .collect();
    let mean = ys.iter().sum::<f64>() / 50.0;
    assert!((mean - 0.05).abs() < 0.03, "{mean}");
    // Another seed, other samples.
    assert_ne!(
        uniform(3, 0, Quantity::StartOffsetY),
        uniform(4, 0, Quantity::StartOffsetY)
    );
}

/// The window plan's reference and corridor in `dir` (planned once per test).
fn plan_into(dir: &Path) -> PathBuf {
    let sc = Scenario::load(scenarios().join("window.toml")).unwrap();
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    let reference = dir.join("reference.csv");
    std::fs::write(&reference, p.reference().to_csv(&sc.params)).unwrap();
    let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
    std::fs::write(dir.join("corridor.csv"), corridor.to_csv()).unwrap();
    reference
}

fn sweep_file(dir: &Path, name: &str, reference: &Path, body: &str) -> PathBuf {
    sweep_file_of(&scenarios().join("window.toml"), dir, name, reference, body)
}

fn sweep_file_of(scenario: &Path, dir: &Path, name: &str, reference: &Path, body: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "scenario = \"{}\"\nreference = \"{}\"\n{body}",
        scenario.display(),
        reference.display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn quadload_sweep(file: &Path, out: &Path, threads: usize) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_quadload"))
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--threads", &threads.to_string(), "--quiet"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    std::fs::read_to_string(out.join("results.csv")).unwrap()
}

#[test]
fn a_sweep_gives_the_same_table_on_one_thread_and_on_two_and_each_row_as_flown_alone() {
    let dir = tempfile::tempdir().unwrap();
    let reference = plan_into(dir.path());
    let file = sweep_file(
        dir.path(),
        "sweep.toml",
        &reference,
        "[grid]\nload_mass_factor = [1.0, 1.2]\n[random]\nruns = 3\nseed = 11\n\
         start_offset_y = [-0.05, 0.05]\nstart_offset_z = [-0.03, 0.03]\n",
    );
    let one = quadload_sweep(&file, &dir.path().join("one"), 1);
    let two = quadload_sweep(&file, &dir.path().join("two"), 2);
    assert_eq!(one, two, "the table depends on the threads");
    let parquet = |run: &str| std::fs::read(dir.path().join(run).join("results.parquet")).unwrap();
    assert!(
        parquet("one") == parquet("two"),
        "results.parquet depends on the threads"
    );
    let lines: Vec<&str> = one.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 2 * 3, "{one}");
    // Nominal-mass runs succeed; the table says so.
    let success = lines[0].split(',').position(|c| c == "success").unwrap();
    assert!(
        lines[1..]
            .iter()
            .filter(|l| l.split(',').nth(success) == Some("true"))
            .count()
            >= 6,
        "{one}"
    );
    for name in [
        "timings.csv",
        "timings.parquet",
        "summary.json",
        "summary.md",
    ] {
        assert!(dir.path().join("one").join(name).is_file(), "{name}");
    }

    // Rows 4 and 10 flown alone, each in a fresh session: the same rows.
    let sweep = SweepFile::load(&file).unwrap();
    let prepared = prepare(
        &sweep,
        &dir.path().join("alone"),
        &library_search_dirs(None),
        &quiet,
    )
    .unwrap();
    let all = runs(&sweep);
    for k in [4usize, 10] {
        let alone = execute(&sweep, &prepared, &all[k..=k], 1, &quiet).unwrap();
        let row = quadload_experiment::sweep::table::results_csv(&alone);
        let row = row.lines().nth(1).unwrap();
        assert_eq!(row, lines[1 + k], "run {k}");
    }
}

#[test]
fn a_run_whose_fmu_refuses_its_parameters_is_a_failed_row_and_the_session_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let reference = plan_into(dir.path());
    // The window scenario with F_min = 1 N: F_max = 0.1 x 5.7 N is below it, and the
    // controller refuses the limits at initialization.
    let window = std::fs::read_to_string(scenarios().join("window.toml")).unwrap();
    assert!(window.contains("F_min = 0.0"));
    let scenario = dir.path().join("window_f_min.toml");
    std::fs::write(&scenario, window.replace("F_min = 0.0", "F_min = 1.0")).unwrap();
    let file = sweep_file_of(
        &scenario,
        dir.path(),
        "refused.toml",
        &reference,
        "controllers = [\"lqr\"]\n[grid]\nrotor_limit_factor = [1.0, 0.1, 1.0]\n",
    );
    let table = quadload_sweep(&file, &dir.path().join("out"), 1);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 4, "{table}");
    assert!(
        lines[2].contains(",false,") && lines[2].contains("F_max"),
        "{}",
        lines[2]
    );
    // The runs before and after the failed one in the same session are the same flight.
    let strip = |l: &str| l.split_once(',').map(|(_, rest)| rest.to_string()).unwrap();
    assert_eq!(strip(lines[1]), strip(lines[3]));
    assert!(lines[1].contains(",true,"), "{}", lines[1]);
}

/// Gusts (the plant's force inputs driven by the master) and sensor noise (the controllers'
/// `sigma_*`): a zero gust and zero noise fly exactly the plain closed loop, bit for bit; a
/// gust on the load and noise change the flight; the table does not depend on the threads.
#[test]
fn gusts_and_sensor_noise_change_the_flight_and_zero_ones_change_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let reference = plan_into(dir.path());
    let random = "[random]\nruns = 2\nseed = 5\nstart_offset_y = [-0.05, 0.05]\n";
    let plain = sweep_file(dir.path(), "plain.toml", &reference, random);
    let disturbed_file = sweep_file(
        dir.path(),
        "disturbed.toml",
        &reference,
        &format!(
            "[grid]\ngust_amplitude = [0.0, 0.2]\nnoise_level = [0.0, 1.0]\ngust_time = [1.0]\n\
             {random}[gust]\nbody = \"load\"\nduration = 0.5\n"
        ),
    );
    let plain = quadload_sweep(&plain, &dir.path().join("plain"), 2);
    let one = quadload_sweep(&disturbed_file, &dir.path().join("one"), 1);
    let two = quadload_sweep(&disturbed_file, &dir.path().join("two"), 2);
    assert_eq!(one, two, "the table depends on the threads");
    let rows = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let header: Vec<&str> = one.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (success, rms, max) = (col("success"), col("rms_load_error"), col("max_load_error"));
    let (plain, disturbed) = (rows(&plain), rows(&one));
    assert_eq!((plain.len(), disturbed.len()), (4, 16));
    let metric = |r: &[String], k: usize| r[k].parse::<f64>().unwrap();
    let (controller, sample_col) = (col("controller"), col("sample"));
    let (gust_col, noise_col) = (col("gust_amplitude"), col("noise_level"));
    for c in ["lqr", "mpc"] {
        for sample in ["0", "1"] {
            let at = |gust: &str, noise: &str| {
                let found: Vec<&Vec<String>> = disturbed
                    .iter()
                    .filter(|r| r[controller] == c && r[sample_col] == sample)
                    .filter(|r| r[gust_col] == gust && r[noise_col] == noise)
                    .collect();
                assert_eq!(
                    found.len(),
                    1,
                    "{c} sample {sample} gust {gust} noise {noise}"
                );
                found[0].clone()
            };
            let nominal = plain
                .iter()
                .find(|r| r[controller] == c && r[sample_col] == sample)
                .unwrap();
            let (calm, gust, noisy, both) = (
                at("0.0", "0.0"),
                at("0.2", "0.0"),
                at("0.0", "1.0"),
                at("0.2", "1.0"),
            );
            assert_eq!(calm[success..], nominal[success..], "{c} sample {sample}");
            assert!(
                metric(&gust, max) > metric(nominal, max) + 1e-3,
                "a 0.2 N gust on the load moves it off the reference: {gust:?} vs {nominal:?}"
            );
            assert_ne!(
                metric(&noisy, rms),
                metric(nominal, rms),
                "noise changes the flight"
            );
            assert_ne!(metric(&both, rms), metric(&gust, rms));
            assert_ne!(metric(&both, rms), metric(&noisy, rms));
        }
    }
    // Noise of one sample is the same for both controllers' flights of it, and a sample's
    // noise differs from the other's (the seeds of design::noise_seed).
    let sweep = SweepFile::load(&disturbed_file).unwrap();
    let all = runs(&sweep);
    let seed = |k: usize| quadload_experiment::sweep::design::noise_seed(&sweep, &all[k]);
    assert_eq!(seed(2), seed(10));
    assert_ne!(seed(2), seed(3));
}

/// One sweep flies each controller on the estimate, on the raw readings and on the truth:
/// three loops per controller, told apart by the table's `estimation`; the noise is the
/// sensor's, so it moves the loops with a sensor and not the one on the truth, and the
/// estimate is nearer the plant's state than the readings.
#[test]
fn the_loops_on_the_estimate_the_readings_and_the_truth_are_flown_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let reference = plan_into(dir.path());
    let file = sweep_file(
        dir.path(),
        "loops.toml",
        &reference,
        "controllers = [\"lqr\"]\nestimation = [\"estimate\", \"readings\", \"truth\"]\n\
         [grid]\nnoise_level = [0.0, 1.0]\n",
    );
    let table = quadload_sweep(&file, &dir.path().join("out"), 2);
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6, "{table}");
    let (estimation, noise) = (col("estimation"), col("noise_level"));
    let (rms, estimate) = (col("rms_load_error"), col("rms_estimate_error"));
    let at = |loop_name: &str, level: &str| {
        rows.iter()
            .find(|r| r[estimation] == loop_name && r[noise] == level)
            .unwrap_or_else(|| panic!("{loop_name} {level}: {table}"))
    };
    let value = |r: &[&str], k: usize| r[k].parse::<f64>().unwrap();
    for level in ["0.0", "1.0"] {
        assert_eq!(
            at("truth", level)[estimate],
            "",
            "the truth has no estimate"
        );
    }
    // Noise-free: every loop flies the same flight to a few nanometres; the estimate and the
    // readings are the plant's state.
    let calm = value(at("truth", "0.0"), rms);
    for name in ["estimate", "readings"] {
        let r = at(name, "0.0");
        assert!((value(r, rms) - calm).abs() < 1e-6, "{name}: {r:?}");
        assert!(value(r, estimate) < 1e-6, "{name}: {r:?}");
    }
    // Noise enters through the sensor only.
    assert_eq!(at("truth", "1.0")[rms..], at("truth", "0.0")[rms..]);
    let (on_estimate, on_readings) = (at("estimate", "1.0"), at("readings", "1.0"));
    assert_ne!(value(on_estimate, rms), calm);
    assert!(
        value(on_estimate, estimate) < value(on_readings, estimate) / 3.0,
        "{on_estimate:?} vs {on_readings:?}"
    );
    let summary = std::fs::read_to_string(dir.path().join("out/summary.md")).unwrap();
    for name in [
        "| lqr | estimate |",
        "| lqr | readings |",
        "| lqr | truth |",
        "(figures/estimate_error.png)",
    ] {
        assert!(summary.contains(name), "{summary}");
    }
    estimate_band_holds(&dir.path().join("out"), &table);
}

/// The sweep's figure of the estimate's error over time exists and is drawn, and the numbers
/// behind it are the runs' own: each run's series has the RMS `results.csv` gives, and with
/// one run per loop and noise level the band's median is that run's series (its RMS again).
fn estimate_band_holds(out: &Path, table: &str) {
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let expected: Vec<(usize, f64)> = rows
        .iter()
        .filter(|r| !r[col("rms_estimate_error")].is_empty())
        .map(|r| {
            (
                r[col("run")].parse().unwrap(),
                r[col("rms_estimate_error")].parse().unwrap(),
            )
        })
        .collect();
    assert!(!expected.is_empty());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-18;
    let runs = std::fs::read_to_string(out.join("figures/estimate_error_runs.csv")).unwrap();
    let listed: Vec<(usize, f64)> = runs
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect();
    assert_eq!(listed.len(), expected.len(), "{runs}");
    for ((run, rms), (want_run, want)) in listed.iter().zip(&expected) {
        assert_eq!(run, want_run);
        assert!(
            close(*rms, *want),
            "run {run}: {rms} against results.csv's {want}"
        );
    }
    let bands = std::fs::read_to_string(out.join("figures/estimate_error.csv")).unwrap();
    let mut by_band: std::collections::BTreeMap<(String, String, String), Vec<f64>> =
        Default::default();
    for line in bands.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (n, median, p05, p95): (usize, f64, f64, f64) = (
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
            f[6].parse().unwrap(),
            f[7].parse().unwrap(),
        );
        assert!(p05 <= median && median <= p95, "{line}");
        assert_eq!(n, 1, "one run per loop and noise level: {line}");
        by_band
            .entry((f[0].into(), f[1].into(), f[2].into()))
            .or_default()
            .push(median);
    }
    // The loops on a sensor at noise levels 0 and 1: the estimate and the readings.
    assert_eq!(by_band.len(), 4, "{:?}", by_band.keys());
    for ((controller, estimation, level), medians) in &by_band {
        let row = rows
            .iter()
            .find(|r| {
                r[col("controller")] == controller
                    && r[col("estimation")] == estimation
                    && r[col("noise_level")].parse::<f64>().unwrap()
                        == level.parse::<f64>().unwrap()
            })
            .unwrap();
        let want: f64 = row[col("rms_estimate_error")].parse().unwrap();
        let got = (medians.iter().map(|v| v * v).sum::<f64>() / medians.len() as f64).sqrt();
        assert!(
            close(got, want),
            "{controller} {estimation} {level}: {got} vs {want}"
        );
    }
    // Drawn: the noise-level-1 band's line colour is there, and much of the figure is not
    // the white background.
    let png = image::open(out.join("figures/estimate_error.png"))
        .unwrap()
        .to_rgb8();
    let level_one = png.pixels().filter(|p| p.0 == [31, 119, 180]).count();
    let inked = png.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(
        level_one > 200,
        "the noise level 1 line: {level_one} pixels"
    );
    assert!(
        inked > png.len() / 3 / 50,
        "{inked} of {} pixels drawn",
        png.len() / 3
    );
}
