//! Three independent Model Exchange FMUs for the master's ME runner (`tests/data/me_models.c`
//! compiled with `cc -DMODEL=n`, with `tests/data/me_NAME.xml`): a bouncing ball (state
//! events that change the states), an oscillator with an input (no events) and a ticker
//! (time events). Written against the FMI 2.0 standard alone, with known solutions, so that
//! they check the master against FMUs that share no code with ours.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::counter::{write_zip, DATA};

/// One of the test models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeModel {
    /// h' = v, v' = -g; bounces at h = 0 with v := -e v; g = 9.81, e = 0.7, h(0) = 1.
    Ball,
    /// x' = v, v' = -w^2 x + u; w = 2, x(0) = 1.
    Oscillator,
    /// s' = n; n counts the ticks at t = 0.25, 0.5, ... (period 0.25).
    Ticker,
}

impl MeModel {
    pub const ALL: [MeModel; 3] = [MeModel::Ball, MeModel::Oscillator, MeModel::Ticker];

    /// The model identifier (and file names).
    pub fn name(self) -> &'static str {
        match self {
            MeModel::Ball => "ball",
            MeModel::Oscillator => "oscillator",
            MeModel::Ticker => "ticker",
        }
    }

    fn number(self) -> u8 {
        match self {
            MeModel::Ball => 1,
            MeModel::Oscillator => 2,
            MeModel::Ticker => 3,
        }
    }

    /// The compiled shared library, built once per test binary.
    pub fn library(self) -> Vec<u8> {
        static LIBS: OnceLock<std::sync::Mutex<std::collections::HashMap<MeModel, Vec<u8>>>> =
            OnceLock::new();
        let libs = LIBS.get_or_init(Default::default);
        let mut libs = libs.lock().unwrap_or_else(|e| e.into_inner());
        libs.entry(self)
            .or_insert_with(|| {
                let dir = tempfile::tempdir().unwrap();
                let so = dir.path().join(format!("{}.so", self.name()));
                let out = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
                    .args(["-shared", "-fPIC", "-O1", "-Wall", "-Wextra"])
                    .arg(format!("-DMODEL={}", self.number()))
                    .arg("-o")
                    .arg(&so)
                    .arg(Path::new(DATA).join("me_models.c"))
                    .arg("-lm")
                    .output()
                    .expect("cannot run the C compiler `cc`");
                assert!(
                    out.status.success(),
                    "compiling me_models.c for {} failed:\n{}",
                    self.name(),
                    String::from_utf8_lossy(&out.stderr)
                );
                std::fs::read(&so).unwrap()
            })
            .clone()
    }

    /// The model description.
    pub fn description(self) -> String {
        std::fs::read_to_string(Path::new(DATA).join(format!("me_{}.xml", self.name()))).unwrap()
    }

    /// `NAME.fmu` in `dir`.
    pub fn fmu(self, dir: &Path) -> PathBuf {
        let path = dir.join(format!("{}.fmu", self.name()));
        write_zip(
            &path,
            &[
                ("modelDescription.xml", self.description().into_bytes()),
                (
                    &format!("binaries/linux64/{}.so", self.name()),
                    self.library(),
                ),
            ],
        );
        path
    }
}

/// The ball's bounce times up to `until` (h0 = 1, g = 9.81, e = 0.7): t_1 = sqrt(2 h0 / g),
/// t_(k+1) = t_k + 2 e^k sqrt(2 g h0) / g.
pub fn ball_bounce_times(until: f64) -> Vec<f64> {
    let (h0, g, e) = (1.0f64, 9.81f64, 0.7f64);
    let v1 = (2.0 * g * h0).sqrt();
    let mut times = vec![(2.0 * h0 / g).sqrt()];
    let mut k = 1;
    loop {
        let next = times[times.len() - 1] + 2.0 * e.powi(k) * v1 / g;
        if next > until {
            return times;
        }
        times.push(next);
        k += 1;
    }
}
