//! What every figure of the engine shares (the demo's, `crate::demo::figures` and
//! `crate::demo::estimation_figure`, and the sweep's, `crate::sweep::figures` and
//! `crate::sweep::estimate_band`): the error type of a drawing, a figure's failure naming
//! its file, the legend, and the chart of quantities over time (caption, axes, mesh).
//!
//! What must hold: nothing here knows a flight, a sweep or a controller; text is drawn in
//! [`FONT`] (registered by [`crate::font::init_font`]; without it a figure is drawn without
//! text).

use std::ops::Range;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::ExperimentError;
use crate::font::FONT;

/// A drawing's result.
pub(crate) type Res = Result<(), Box<dyn std::error::Error>>;

/// A chart with `f64` axes on a bitmap.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A figure's failure, naming its file.
pub(crate) fn figure_error(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Figure {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// A legend entry for a line series of `color`.
pub(crate) fn line_legend(x: i32, y: i32, color: RGBColor) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
}

/// The chart's legend box at `position`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Res
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
}

/// The time span (from 0 or earlier) and the value span (from 0, 10 % above the largest)
/// of series of `(t, value)` points.
pub(crate) fn time_extent<'s>(
    series: impl Iterator<Item = &'s [(f64, f64)]> + Clone,
) -> (Range<f64>, Range<f64>) {
    let t0 = series
        .clone()
        .flat_map(|e| e.first().map(|p| p.0))
        .fold(f64::MAX, f64::min)
        .min(0.0);
    let t1 = series
        .clone()
        .flat_map(|e| e.last().map(|p| p.0))
        .fold(0.0, f64::max)
        .max(t0 + 0.1);
    let top = series
        .flat_map(|e| e.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        * 1.1
        + 1e-4;
    (t0..t1, 0.0..top)
}

/// A chart over time on `area`: `caption`, the time axis from `t`, the values' axis from
/// `y` described as `y_desc`, the mesh drawn.
pub(crate) fn time_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    caption: &str,
    y_desc: &str,
    (t, y): (Range<f64>, Range<f64>),
) -> Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(t, y)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style((FONT, 16))
        .draw()?;
    Ok(chart)
}
