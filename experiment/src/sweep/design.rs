//! The runs of a sweep: every controller x every grid point x every random sample, each with
//! the value of every quantity ([`Quantity::ALL`]; the nominal value where it is not varied).
//!
//! What must hold: the run list depends on the sweep file only (run `i` is the same whatever
//! runs it and in what order); random sample `k`'s values depend on the seed, `k` and the
//! quantity only (a counter-based generator, SplitMix64), so adding a controller or a grid
//! value does not move the samples; every sample lies in its range.

use crate::closed_loop::{Controller, Estimation};
use crate::sweep::file::{Quantity, SweepFile, QUANTITIES};

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSpec {
    /// Its row in the table (0-based, the order of [`runs`]).
    pub index: usize,
    pub controller: Controller,
    /// What the tracker flies on.
    #[serde(default)]
    pub estimation: Estimation,
    /// The random sample it takes (None without `[random]`).
    pub sample: Option<usize>,
    /// The value of each quantity, in [`Quantity::ALL`]'s order.
    pub values: [f64; QUANTITIES],
}

impl RunSpec {
    pub fn value(&self, q: Quantity) -> f64 {
        self.values[q as usize]
    }
}

/// SplitMix64 of `x`: a well-mixed 64-bit value from a counter.
fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform number in [0, 1) for (seed, sample, quantity).
pub fn uniform(seed: u64, sample: usize, quantity: Quantity) -> f64 {
    let key = splitmix64(seed ^ splitmix64((sample as u64) << 8 | quantity as u64));
    (key >> 11) as f64 / (1u64 << 53) as f64
}

/// The seed of a run's measurement noise (the controllers' `noise_seed`): the same for
/// every controller and grid point of one random sample (common random numbers), different
/// between samples; a non-negative FMI Integer.
pub fn noise_seed(file: &SweepFile, spec: &RunSpec) -> i32 {
    let seed = file.random.as_ref().map_or(0, |r| r.seed);
    let sample = spec.sample.unwrap_or(0) as u64;
    let key = splitmix64(seed ^ splitmix64(sample.wrapping_mul(0x100) ^ 0xC0FF_EE00));
    (key >> 33) as i32
}

/// Every run of `file`, in table order: controllers outermost, then what they fly on, then
/// the grid (the first quantity slowest), then the random samples.
pub fn runs(file: &SweepFile) -> Vec<RunSpec> {
    let mut points: Vec<[f64; QUANTITIES]> = vec![Quantity::ALL.map(Quantity::nominal)];
    for (q, values) in &file.grid {
        points = points
            .iter()
            .flat_map(|p| {
                values.iter().map(move |&v| {
                    let mut p = *p;
                    p[*q as usize] = v;
                    p
                })
            })
            .collect();
    }
    let samples: Vec<Option<usize>> = match &file.random {
        None => vec![None],
        Some(r) => (0..r.runs).map(Some).collect(),
    };
    let mut out = Vec::with_capacity(file.controllers.len() * points.len() * samples.len());
    for &controller in &file.controllers {
        for &estimation in &file.estimation {
            for point in &points {
                for &sample in &samples {
                    let mut values = *point;
                    if let (Some(k), Some(r)) = (sample, &file.random) {
                        for (q, [low, high]) in &r.ranges {
                            values[*q as usize] = low + (high - low) * uniform(r.seed, k, *q);
                        }
                    }
                    out.push(RunSpec {
                        index: out.len(),
                        controller,
                        estimation,
                        sample,
                        values,
                    });
                }
            }
        }
    }
    out
}
