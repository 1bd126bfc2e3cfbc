//! A sweep's figures (PNG): the success rate over each pair of varied quantities, one panel
//! per closed loop: controller and what it flies on (every distinct pair of values a dot, coloured from red, no run succeeded,
//! to green, all did, labelled successes/runs where several runs share it), and the
//! histogram of each run's least clearance per closed loop.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::closed_loop::Controller;
use crate::error::ExperimentError;
use crate::font::FONT;
use crate::sweep::execute::{LoopKey, RunOutcome};
use crate::sweep::file::{Quantity, SweepFile};

use crate::plots::{figure_error, Res};

/// The quantities the sweep varies, in table order.
fn varied(file: &SweepFile) -> Vec<Quantity> {
    let mut q: Vec<Quantity> = file.grid.iter().map(|(q, _)| *q).collect();
    if let Some(r) = &file.random {
        q.extend(r.ranges.iter().map(|(q, _)| *q));
    }
    q.sort();
    q
}

fn rate_color(rate: f64) -> RGBColor {
    let r = rate.clamp(0.0, 1.0);
    RGBColor(
        (214.0 * (1.0 - r) + 44.0 * r) as u8,
        (39.0 * (1.0 - r) + 160.0 * r) as u8,
        (40.0 * (1.0 - r) + 44.0 * r) as u8,
    )
}

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = if hi > lo {
        0.08 * (hi - lo)
    } else {
        0.05 * lo.abs().max(0.1)
    };
    (lo - pad, hi + pad)
}

/// Writes the figures into `dir`; returns their paths.
pub fn write(
    file: &SweepFile,
    rows: &[RunOutcome],
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    // The font is registered by the caller (`crate::font::init_font`, whose warning it
    // reports).
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    let mut written = Vec::new();
    let q = varied(file);
    for (i, &a) in q.iter().enumerate() {
        for &b in &q[i + 1..] {
            let path = dir.join(format!("success_{}_{}.png", a.name(), b.name()));
            success_map(&path, file, rows, a, b).map_err(|e| figure_error(&path, e))?;
            written.push(path);
        }
    }
    let path = dir.join("clearance.png");
    clearance_histogram(&path, file, rows).map_err(|e| figure_error(&path, e))?;
    written.push(path);
    written.extend(super::estimate_band::write(file, rows, dir)?);
    Ok(written)
}

fn success_map(
    path: &Path,
    file: &SweepFile,
    rows: &[RunOutcome],
    a: Quantity,
    b: Quantity,
) -> Res {
    let loops = file.loops();
    let panels = loops.len();
    let root = BitMapBackend::new(path, (520 * panels as u32, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let x_range = range_of(rows.iter().map(|r| r.spec.value(a)));
    let y_range = range_of(rows.iter().map(|r| r.spec.value(b)));
    for (area, &key) in root.split_evenly((1, panels)).iter().zip(&loops) {
        // Success count and runs of every distinct value pair.
        let mut cells: Vec<((f64, f64), usize, usize)> = Vec::new();
        for r in rows.iter().filter(|r| in_loop(key, r)) {
            let key = (r.spec.value(a), r.spec.value(b));
            match cells.iter_mut().find(|(k, _, _)| *k == key) {
                Some(cell) => {
                    cell.1 += usize::from(r.success);
                    cell.2 += 1;
                }
                None => cells.push((key, usize::from(r.success), 1)),
            }
        }
        let ok: usize = cells.iter().map(|c| c.1).sum();
        let n: usize = cells.iter().map(|c| c.2).sum();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{}: {ok}/{n} succeeded", loop_name(file, key)),
                (FONT, 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
        chart
            .configure_mesh()
            .x_desc(a.name())
            .y_desc(b.name())
            .draw()?;
        let shared = cells.iter().any(|c| c.2 > 1);
        let radius = if shared { 12 } else { 5 };
        chart.draw_series(cells.iter().map(|&((x, y), ok, n)| {
            Circle::new((x, y), radius, rate_color(ok as f64 / n as f64).filled())
        }))?;
        if shared {
            chart.draw_series(cells.iter().map(|&((x, y), ok, n)| {
                Text::new(format!("{ok}/{n}"), (x, y), (FONT, 13).into_font())
            }))?;
        }
    }
    root.present()?;
    Ok(())
}

fn controller_name(c: Controller) -> &'static str {
    match c {
        Controller::Lqr => "LQR",
        Controller::Mpc => "MPC",
    }
}

/// Whether `r` is a run of the loop `key`.
fn in_loop(key: LoopKey, r: &RunOutcome) -> bool {
    (r.spec.controller, r.spec.estimation) == key
}

/// The loop's name in the figures: the controller's, with what it flies on when the sweep
/// flies more than one loop per controller.
fn loop_name(file: &SweepFile, (c, e): LoopKey) -> String {
    if file.estimation.len() > 1 {
        format!("{} on the {}", controller_name(c), e.name())
    } else {
        controller_name(c).to_string()
    }
}

fn clearance_histogram(path: &Path, file: &SweepFile, rows: &[RunOutcome]) -> Res {
    let root = BitMapBackend::new(path, (900, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let loops = file.loops();
    let least = |key: LoopKey| -> Vec<f64> {
        rows.iter()
            .filter(|r| in_loop(key, r))
            .filter_map(|r| r.flown.as_ref().ok().and_then(|(m, _)| m.min_clearance))
            .collect()
    };
    let all: Vec<f64> = loops.iter().flat_map(|&key| least(key)).collect();
    if all.is_empty() {
        root.draw(&Text::new(
            "no clearance (no obstacles, or every run failed)",
            (20, 20),
            (FONT, 20).into_font(),
        ))?;
        root.present()?;
        return Ok(());
    }
    let (lo, hi) = range_of(all.iter().copied());
    let bins = 30usize;
    let width = (hi - lo) / bins as f64;
    let counts = |values: &[f64]| -> Vec<usize> {
        let mut c = vec![0usize; bins];
        for v in values {
            let k = (((v - lo) / width) as usize).min(bins - 1);
            c[k] += 1;
        }
        c
    };
    let per: Vec<(LoopKey, Vec<usize>)> = loops
        .iter()
        .map(|&key| (key, counts(&least(key))))
        .collect();
    let top = per
        .iter()
        .flat_map(|(_, c)| c.iter().copied())
        .max()
        .unwrap_or(1)
        .max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption("Least clearance of each run (m)", (FONT, 22))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, 0usize..top + 1)?;
    chart
        .configure_mesh()
        .x_desc("least clearance over the flight (m)")
        .y_desc("runs")
        .draw()?;
    let colors = [
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    for (k, (key, counts)) in per.iter().enumerate() {
        let color = colors[k % colors.len()];
        let shift = width * 0.5 * k as f64 / per.len().max(1) as f64;
        chart
            .draw_series(
                counts
                    .iter()
                    .enumerate()
                    .filter(|(_, &n)| n > 0)
                    .map(|(i, &n)| {
                        let x0 = lo + i as f64 * width + shift;
                        Rectangle::new(
                            [(x0, 0), (x0 + width / per.len() as f64, n)],
                            color.mix(0.8).filled(),
                        )
                    }),
            )?
            .label(loop_name(file, *key))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
