//! The error of the estimate over time, over a sweep's runs: for each closed loop that
//! flies on a sensor (controller and estimation) and each noise level, at every recorded
//! time the median and the 5 % and 95 % quantiles (the 90 % band) of the runs' load-position
//! error of what the tracker was given against the plant's state
//! (`crate::metrics::estimate_errors`, the series whose RMS is `rms_estimate_error` in
//! `results.csv`).
//!
//! Written into the sweep's `figures/`: `estimate_error.png` (one panel per loop, a line and
//! a shaded band per noise level), `estimate_error.csv` (the numbers drawn: loop, noise
//! level, time, runs, median, p05, p95) and `estimate_error_runs.csv` (each run's samples
//! and the RMS of the series the figure took, to check against `results.csv`).
//!
//! What must hold: a run that failed or flew on the truth adds nothing; the quantiles at a
//! time are over the runs that reached it (a run that ended early stops counting); the
//! figure's value axis ends above 98 % of the band's upper edge (what lies above is clipped
//! and is in the CSV).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::closed_loop::Estimation;
use crate::error::ExperimentError;
use crate::metrics::rms;
use crate::plots::{draw_legend, figure_error, line_legend, time_chart, Res};
use crate::sweep::execute::{LoopKey, RunOutcome};
use crate::sweep::file::{Quantity, SweepFile};

/// The colours of the noise levels, in increasing order (then repeated).
const LEVEL_COLORS: [RGBColor; 5] = [
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

/// One band: a loop at a noise level, at each time `(t, runs, median, p05, p95)`.
pub struct Band {
    pub key: LoopKey,
    pub noise_level: f64,
    pub points: Vec<(f64, usize, f64, f64, f64)>,
}

/// The `q` quantile of sorted `v` (linear between order statistics).
fn quantile(v: &[f64], q: f64) -> f64 {
    let x = q * (v.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
}

/// The bands of `rows`: loops in the file's order, noise levels increasing.
pub fn bands(file: &SweepFile, rows: &[RunOutcome]) -> Vec<Band> {
    let mut out = Vec::new();
    for key in file.loops() {
        if key.1 == Estimation::Truth {
            continue;
        }
        let traces = |level: Option<f64>| {
            rows.iter()
                .filter(move |r| (r.spec.controller, r.spec.estimation) == key)
                .filter(move |r| level.is_none_or(|l| r.spec.value(Quantity::NoiseLevel) == l))
                .filter_map(|r| r.estimate_error.as_deref())
        };
        let mut levels: Vec<f64> = rows
            .iter()
            .filter(|r| (r.spec.controller, r.spec.estimation) == key && r.estimate_error.is_some())
            .map(|r| r.spec.value(Quantity::NoiseLevel))
            .collect();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        for level in levels {
            let longest = traces(Some(level)).map(<[_]>::len).max().unwrap_or(0);
            let points = (0..longest)
                .filter_map(|k| {
                    let mut at: Vec<(f64, f64)> = traces(Some(level))
                        .filter_map(|e| e.get(k).copied())
                        .collect();
                    let t = at.first()?.0;
                    at.sort_by(|a, b| a.1.total_cmp(&b.1));
                    let v: Vec<f64> = at.iter().map(|p| p.1).collect();
                    Some((
                        t,
                        v.len(),
                        quantile(&v, 0.5),
                        quantile(&v, 0.05),
                        quantile(&v, 0.95),
                    ))
                })
                .collect();
            out.push(Band {
                key,
                noise_level: level,
                points,
            });
        }
    }
    out
}

fn loop_label((c, e): LoopKey) -> String {
    format!("{} on the {}", c.name().to_uppercase(), e.name())
}

/// The numbers drawn, as CSV.
fn bands_csv(bands: &[Band]) -> String {
    let mut s = String::from("controller,estimation,noise_level,time,runs,median,p05,p95\n");
    for b in bands {
        for (t, n, median, p05, p95) in &b.points {
            let _ = writeln!(
                s,
                "{},{},{:?},{t:?},{n},{median:?},{p05:?},{p95:?}",
                b.key.0.name(),
                b.key.1.name(),
                b.noise_level
            );
        }
    }
    s
}

/// Each run's series as the figure took it: its samples and their RMS.
fn runs_csv(rows: &[RunOutcome]) -> String {
    let mut s = String::from("run,samples,rms_estimate_error\n");
    for r in rows {
        if let Some(e) = &r.estimate_error {
            let values: Vec<f64> = e.iter().map(|p| p.1).collect();
            let _ = writeln!(s, "{},{},{:?}", r.spec.index, values.len(), rms(&values));
        }
    }
    s
}

/// Writes the figure and its numbers into `dir` (when some run flew on a sensor); returns
/// the paths written.
pub fn write(
    file: &SweepFile,
    rows: &[RunOutcome],
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let bands = bands(file, rows);
    if bands.is_empty() {
        return Ok(Vec::new());
    }
    let mut written = Vec::new();
    for (name, text) in [
        ("estimate_error.csv", bands_csv(&bands)),
        ("estimate_error_runs.csv", runs_csv(rows)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| ExperimentError::io(&path, e))?;
        written.push(path);
    }
    let path = dir.join("estimate_error.png");
    draw(&path, &bands).map_err(|e| figure_error(&path, e))?;
    written.push(path);
    Ok(written)
}

fn draw(path: &Path, bands: &[Band]) -> Res {
    let mut keys: Vec<LoopKey> = bands.iter().map(|b| b.key).collect();
    keys.dedup();
    let root = BitMapBackend::new(path, (1000, 420 * keys.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((keys.len(), 1));
    for (area, key) in panels.iter().zip(&keys) {
        let mine: Vec<&Band> = bands.iter().filter(|b| b.key == *key).collect();
        let all = mine.iter().flat_map(|b| b.points.iter());
        let t0 = all.clone().map(|p| p.0).fold(f64::MAX, f64::min).min(0.0);
        let t1 = all.clone().map(|p| p.0).fold(0.0, f64::max).max(t0 + 0.1);
        // The axis holds the bands but for their 2 % highest instants: a run that diverged
        // (the estimate of a load metres away) must not flatten every other band.
        let mut highs: Vec<f64> = all.map(|p| p.4).filter(|v| v.is_finite()).collect();
        highs.sort_by(f64::total_cmp);
        let top = if highs.is_empty() {
            0.0
        } else {
            quantile(&highs, 0.98)
        } * 1.2
            + 1e-4;
        let caption = format!(
            "{}: error of the estimate, median and 90 % band over runs",
            loop_label(*key)
        );
        let mut chart = time_chart(area, &caption, "|p_L,est - p_L| (m)", (t0..t1, 0.0..top))?;
        for (i, band) in mine.iter().enumerate() {
            let color = LEVEL_COLORS[i % LEVEL_COLORS.len()];
            let outline: Vec<(f64, f64)> = band
                .points
                .iter()
                .map(|p| (p.0, p.4))
                .chain(band.points.iter().rev().map(|p| (p.0, p.3)))
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(
                outline,
                color.mix(0.2).filled(),
            )))?;
            let runs = band.points.first().map_or(0, |p| p.1);
            chart
                .draw_series(LineSeries::new(
                    band.points.iter().map(|p| (p.0, p.2)),
                    color.stroke_width(2),
                ))?
                .label(format!("noise level {} ({runs} runs)", band.noise_level))
                .legend(move |(x, y)| line_legend(x, y, color));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}
