//! The report's figure of what the trackers flew on: for the flights of one experiment,
//! the load's tracking error over time (left) beside the error of the load position the
//! tracker was given, the estimate (or the reading), against the plant's flown state
//! (right), each controller in its colour.
//!
//! What must hold: the errors drawn are `crate::metrics::load_errors` and
//! `crate::metrics::estimate_errors` of the flown result, the ones the report's table
//! gives as RMS (its legend repeats that RMS); a flight on the truth has no right-hand
//! series.

use std::path::Path;

use plotters::prelude::*;

use super::figures::{controller_color, label};
use super::{column, Flight};
use crate::closed_loop::Role;
use crate::error::ExperimentError;
use crate::metrics::{estimate_errors, load_errors, rms};
use crate::plots::{draw_legend, figure_error, line_legend, time_chart, time_extent, Res};

/// One flight's two error series, `(t, m)`.
struct Errors {
    tracking: Vec<(f64, f64)>,
    estimate: Option<Vec<(f64, f64)>>,
}

fn errors_of(flight: &Flight) -> Result<Errors, ExperimentError> {
    let r = &flight.result;
    let tracking = load_errors(
        &r.time(),
        &column(r, &Role::Plant.column("y_L"))?,
        &column(r, &Role::Plant.column("z_L"))?,
        &column(r, &Role::Tracker.column("y_L_ref"))?,
        &column(r, &Role::Tracker.column("z_L_ref"))?,
    );
    let estimate = estimate_errors(r, "y_L", "z_L")?;
    Ok(Errors { tracking, estimate })
}

/// The figure for `flights` (one experiment, one variant) into `path`, titled `title`.
pub fn estimation_errors(
    path: &Path,
    title: &str,
    flights: &[&Flight],
) -> Result<(), ExperimentError> {
    let errors = flights
        .iter()
        .map(|f| errors_of(f))
        .collect::<Result<Vec<_>, _>>()?;
    draw(path, title, flights, &errors).map_err(|e| figure_error(path, e))
}

fn draw(path: &Path, title: &str, flights: &[&Flight], errors: &[Errors]) -> Res {
    let root = BitMapBackend::new(path, (1400, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let tracking: Vec<&[(f64, f64)]> = errors.iter().map(|e| e.tracking.as_slice()).collect();
    let estimate: Vec<&[(f64, f64)]> = errors
        .iter()
        .filter_map(|e| e.estimate.as_deref())
        .collect();
    let sides = [
        (
            format!("{title}: load tracking error"),
            "|p_L - p_L,ref| (m)",
            tracking,
        ),
        (
            format!("{title}: error of the estimate"),
            "|p_L,est - p_L| (m)",
            estimate,
        ),
    ];
    for (side, (area, (caption, y_desc, series))) in panels.iter().zip(sides).enumerate() {
        let mut chart = time_chart(area, &caption, y_desc, time_extent(series.iter().copied()))?;
        for (flight, e) in flights.iter().zip(errors) {
            let points = match side {
                0 => Some(&e.tracking),
                _ => e.estimate.as_ref(),
            };
            let Some(points) = points else { continue };
            let color = controller_color(flight.controller);
            let value = rms(&points.iter().map(|p| p.1).collect::<Vec<_>>());
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(format!("{} (RMS {value:.3e} m)", label(flight.controller)))
                .legend(move |(x, y)| line_legend(x, y, color));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}
