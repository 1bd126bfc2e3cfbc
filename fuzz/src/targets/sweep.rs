//! `sweep`: the sweep file reader of `quadload sweep` (`SweepFile::parse`: TOML syntax, the
//! file's shape, every quantity's range, the success criteria, `[noise]` and `[gust]`), then
//! the run list it gives.
//!
//! What must hold: every refusal names the file and a field; an accepted file's run count is
//! controllers x grid points x samples (at most `MAX_RUNS`), every run takes each varied
//! quantity's grid value or a sample inside its range and the nominal value elsewhere, and
//! the same text gives the same runs twice.

use quadload_experiment::sweep::design::runs;
use quadload_experiment::sweep::file::{Quantity, SweepFile, MAX_RUNS};

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

const ORIGIN: &str = "fuzz-sweep.toml";

/// Runs listed in full at most (a larger list is only counted: 10^7 runs are a valid file
/// but not a fuzz input's business to allocate).
const LISTED: usize = 20_000;

pub const TARGET: Target = Target {
    name: "sweep",
    about:
        "quadload sweep file TOML (shape, quantity ranges, success, noise, gust), then its run list",
    format: Format::Text,
    dictionary: &[
        "scenario = ",
        "reference = ",
        "controllers = ",
        "[\"lqr\", \"mpc\"]",
        "[\"lqr\"]",
        "after_reference = ",
        "step = ",
        "[grid]\n",
        "[random]\n",
        "runs = ",
        "seed = ",
        "load_mass_factor = ",
        "rotor_limit_factor = ",
        "start_offset_y = ",
        "start_offset_z = ",
        "noise_level = ",
        "gust_amplitude = ",
        "gust_time = ",
        "[success]\n",
        "goal_tolerance = ",
        "min_clearance = ",
        "max_slack_time = ",
        "[noise]\n",
        "position = ",
        "angle = ",
        "velocity = ",
        "rate = ",
        "[gust]\n",
        "body = \"load\"",
        "body = \"quadrotor\"",
        "direction = ",
        "duration = ",
        "steady = ",
        "[1.0, 1.1]",
        "[-0.1, 0.1]",
        "[0.0]",
        "[",
        "]",
        "=",
        "\"",
        ",",
        "\n",
        "#",
        "inf",
        "nan",
        "-0.0",
        "1e308",
        "18446744073709551615",
    ],
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run,
};

fn run(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let file = match SweepFile::parse(&text, std::path::Path::new(ORIGIN)) {
        Ok(file) => file,
        Err(error) => {
            let message = error.to_string();
            assert!(
                message.contains(ORIGIN),
                "a sweep file error must name the file: {message}"
            );
            return Outcome::refused(message);
        }
    };
    let points: usize = file.grid.iter().map(|(_, v)| v.len()).product();
    let samples = file.random.as_ref().map_or(1, |r| r.runs);
    let count = file.controllers.len() * points * samples;
    assert!((1..=MAX_RUNS).contains(&count), "{count} runs accepted");
    if count > LISTED {
        return Outcome::Accepted;
    }
    let list = runs(&file);
    assert_eq!(list.len(), count);
    for (i, r) in list.iter().enumerate() {
        assert_eq!(r.index, i);
        for q in Quantity::ALL {
            let v = r.value(q);
            let in_grid = file
                .grid
                .iter()
                .find(|(g, _)| *g == q)
                .map(|(_, values)| values.contains(&v));
            let in_range = file.random.as_ref().and_then(|rand| {
                rand.ranges
                    .iter()
                    .find(|(g, _)| *g == q)
                    .map(|(_, [low, high])| *low <= v && v <= *high)
            });
            match (in_grid, in_range) {
                (Some(ok), None) | (None, Some(ok)) => assert!(ok, "run {i}: {q:?} = {v}"),
                (None, None) => assert_eq!(v, q.nominal(), "run {i}: {q:?}"),
                (Some(_), Some(_)) => panic!("{q:?} in [grid] and [random] was accepted"),
            }
        }
    }
    assert_eq!(list, runs(&file), "the same file gave other runs");
    Outcome::Accepted
}
