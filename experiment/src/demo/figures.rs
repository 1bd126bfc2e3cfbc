//! The demo's figures (PNG, plotters' bitmap backend); the flights' animations (GIF) are
//! [`super::animation`]'s, drawn with the helpers here.
//!
//! Text is drawn in [`FONT`] (registered by [`crate::font::init_font`]); without the font
//! file the figures are still drawn, without text.

use std::path::Path;

use plotters::prelude::*;
use quadload_planner::scenario::Scenario;
use quadload_planner::trajectory::Trajectory;
use quadload_reference::Reference;

use super::{column, Flight};
use crate::closed_loop::{Controller, Role};
use crate::error::ExperimentError;
use crate::font::FONT;

use crate::plots::{draw_legend, line_legend, time_chart, time_extent};
pub(super) use crate::plots::{figure_error, Res};

pub(super) const LQR_COLOR: RGBColor = RGBColor(214, 39, 40);
pub(super) const MPC_COLOR: RGBColor = RGBColor(31, 119, 180);
const OBSTACLE: RGBColor = RGBColor(150, 150, 150);

pub(super) fn controller_color(controller: Controller) -> RGBColor {
    match controller {
        Controller::Lqr => LQR_COLOR,
        Controller::Mpc => MPC_COLOR,
    }
}

pub(super) fn label(controller: Controller) -> String {
    controller.name().to_uppercase()
}

fn to_message<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Pixel size with equal axis scales for the world box.
pub(super) fn world_size(scenario: &Scenario, width: u32) -> (u32, u32) {
    let [y0, y1] = scenario.bounds.world_y;
    let [z0, z1] = scenario.bounds.world_z;
    let plot_w = width as f64 - 90.0;
    let h = (plot_w * (z1 - z0) / (y1 - y0) + 110.0).clamp(300.0, 1100.0);
    (width, h as u32)
}

pub(super) fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    scenario: &Scenario,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    for (i, obstacle) in scenario.obstacles.iter().enumerate() {
        let v: Vec<(f64, f64)> = obstacle
            .polygon
            .vertices()
            .iter()
            .map(|p| (p[0], p[1]))
            .collect();
        let mut closed = v.clone();
        closed.push(v[0]);
        let a = chart
            .draw_series(std::iter::once(Polygon::new(v, OBSTACLE.mix(0.7).filled())))
            .map_err(to_message)?;
        if i == 0 {
            a.label("obstacle").legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 18, y + 6)], OBSTACLE.mix(0.7).filled())
            });
        }
        chart
            .draw_series(std::iter::once(PathElement::new(closed, BLACK)))
            .map_err(to_message)?;
    }
    Ok(())
}

pub(super) fn closed(poly: &quadload_planner::geometry::ConvexPolygon) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = poly.vertices().iter().map(|p| (p[0], p[1])).collect();
    v.push(v[0]);
    v
}

/// A chart of the scenario's world box in the y-z plane with its obstacles drawn.
fn world_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    scenario: &Scenario,
    caption: String,
    (x_desc, y_desc): (&str, &str),
) -> Result<
    ChartContext<
        'a,
        BitMapBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    Box<dyn std::error::Error>,
> {
    let [y0, y1] = scenario.bounds.world_y;
    let [z0, z1] = scenario.bounds.world_z;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 24))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(y0..y1, z0..z1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 16))
        .draw()?;
    draw_obstacles(&mut chart, scenario)?;
    Ok(chart)
}

/// Fig. 2: the planned trajectory in the y-z plane.
pub fn plan_figure(
    path: &Path,
    scenario: &Scenario,
    traj: &Trajectory,
) -> Result<(), ExperimentError> {
    plan_figure_inner(path, scenario, traj).map_err(|e| figure_error(path, e))
}

fn plan_figure_inner(path: &Path, scenario: &Scenario, traj: &Trajectory) -> Res {
    let root = BitMapBackend::new(path, world_size(scenario, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let t_final = traj.h * traj.n() as f64;
    let link = if scenario.params.link == quadload_physics::Link::RigidRod {
        "rod"
    } else {
        "cable"
    };
    let caption = format!(
        "{}: planned trajectory (T = {t_final:.2} s, {link} link)",
        scenario.name
    );
    let mut chart = world_chart(&root, scenario, caption, ("y (m)", "z (m)"))?;
    let every = (traj.states.len() / 12).max(1);
    for (i, k) in (0..traj.states.len()).step_by(every).enumerate() {
        let x = &traj.states[k];
        let (a, b) = scenario.world().link_segment(x);
        let c = chart.draw_series(std::iter::once(PathElement::new(
            vec![(a[0], a[1]), (b[0], b[1])],
            RGBColor(90, 90, 90).stroke_width(1),
        )))?;
        if i == 0 {
            c.label("cable / rod")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(90, 90, 90)));
        }
        let q = chart.draw_series(std::iter::once(PathElement::new(
            closed(&scenario.world().quad_polygon(x)),
            MPC_COLOR.stroke_width(2),
        )))?;
        if i == 0 {
            q.label("quadrotor box").legend(|(x, y)| {
                Rectangle::new([(x, y - 4), (x + 18, y + 4)], MPC_COLOR.stroke_width(2))
            });
        }
        let l = chart.draw_series(std::iter::once(PathElement::new(
            closed(&scenario.world().load_polygon(x)),
            LQR_COLOR.stroke_width(2),
        )))?;
        if i == 0 {
            l.label("load box").legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 12, y + 6)], LQR_COLOR.stroke_width(2))
            });
        }
    }
    chart
        .draw_series(LineSeries::new(
            traj.states.iter().map(|x| (x[0], x[1])),
            BLACK.stroke_width(2),
        ))?
        .label("load path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            traj.states.iter().map(|x| {
                let (_, q) = scenario.world().link_segment(x);
                (q[0], q[1])
            }),
            MPC_COLOR.mix(0.6),
        ))?
        .label("quadrotor path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], MPC_COLOR.mix(0.6)));
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Fig. 3: load path, reference vs LQR vs MPC.
pub fn load_paths(
    path: &Path,
    scenario: &Scenario,
    reference: &Reference,
    flights: &[&Flight],
    f_max: f64,
) -> Result<(), ExperimentError> {
    load_paths_inner(path, scenario, reference, flights, f_max).map_err(|e| figure_error(path, e))
}

fn load_paths_inner(
    path: &Path,
    scenario: &Scenario,
    reference: &Reference,
    flights: &[&Flight],
    f_max: f64,
) -> Res {
    let root = BitMapBackend::new(path, world_size(scenario, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let caption = format!(
        "{}: load path under tight limits (F_max = {f_max:.2} N)",
        scenario.name
    );
    let mut chart = world_chart(&root, scenario, caption, ("y_L (m)", "z_L (m)"))?;
    chart
        .draw_series(DashedLineSeries::new(
            reference.states.iter().map(|x| (x[0], x[1])),
            8,
            5,
            BLACK.stroke_width(2),
        ))?
        .label("reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    for flight in flights {
        let (r, c) = (&flight.result, flight.controller);
        let y = column(r, &Role::Plant.column("y_L"))?;
        let z = column(r, &Role::Plant.column("z_L"))?;
        let color = controller_color(c);
        chart
            .draw_series(LineSeries::new(y.into_iter().zip(z), color.stroke_width(2)))?
            .label(label(c))
            .legend(move |(x, y)| line_legend(x, y, color));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present()?;
    Ok(())
}

/// Fig. 4: rotor thrusts over time, one panel per controller, with the limits.
pub fn thrusts(
    path: &Path,
    name: &str,
    flights: &[&Flight],
    f_min: f64,
    f_max: f64,
) -> Result<(), ExperimentError> {
    thrusts_inner(path, name, flights, f_min, f_max).map_err(|e| figure_error(path, e))
}

fn thrusts_inner(path: &Path, name: &str, flights: &[&Flight], f_min: f64, f_max: f64) -> Res {
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("{name}: rotor thrusts under tight limits [{f_min:.2}, {f_max:.2}] N"),
        (FONT, 24),
    )?;
    let panels = root.split_evenly((flights.len().max(1), 1));
    for (flight, area) in flights.iter().zip(panels.iter()) {
        let (r, c) = (&flight.result, flight.controller);
        let t = r.time();
        let f1 = column(r, &Role::Tracker.column("F1"))?;
        let f2 = column(r, &Role::Tracker.column("F2"))?;
        let t1 = t.last().copied().unwrap_or(1.0);
        let top = f_max * 1.1 + 0.2;
        let mut chart = ChartBuilder::on(area)
            .caption(label(c), (FONT, 18))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(t[0]..t1, (f_min - 0.3)..top)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("thrust (N)")
            .label_style((FONT, 15))
            .draw()?;
        // Held inputs, drawn as steps: row k >= 1 holds the command applied over the step
        // that ends at t[k] (row 0's, from before the first measurement, was never applied).
        let step = |f: &[f64]| -> Vec<(f64, f64)> {
            let mut v = Vec::with_capacity(2 * f.len());
            for (k, x) in f.iter().enumerate().skip(1) {
                v.push((t[k - 1], *x));
                v.push((t[k], *x));
            }
            v
        };
        chart
            .draw_series(LineSeries::new(step(&f1), LQR_COLOR.stroke_width(2)))?
            .label("F1")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], LQR_COLOR.stroke_width(2))
            });
        chart
            .draw_series(LineSeries::new(step(&f2), MPC_COLOR.stroke_width(2)))?
            .label("F2")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], MPC_COLOR.stroke_width(2))
            });
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t[0], f_max), (t1, f_max)],
                8,
                5,
                BLACK.stroke_width(2),
            ))?
            .label("F_min, F_max")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
        chart.draw_series(DashedLineSeries::new(
            vec![(t[0], f_min), (t1, f_min)],
            8,
            5,
            BLACK.stroke_width(2),
        ))?;
        chart
            .configure_series_labels()
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Fig. 5: load tracking error over time, both controllers.
pub fn errors(
    path: &Path,
    name: &str,
    flights: &[&Flight],
    plant_m_l: f64,
    model_m_l: f64,
) -> Result<(), ExperimentError> {
    errors_inner(path, name, flights, plant_m_l, model_m_l).map_err(|e| figure_error(path, e))
}

fn errors_inner(
    path: &Path,
    name: &str,
    flights: &[&Flight],
    plant_m_l: f64,
    model_m_l: f64,
) -> Res {
    let root = BitMapBackend::new(path, (1000, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut series = Vec::new();
    for flight in flights {
        let (r, c) = (&flight.result, flight.controller);
        let e = super::load_errors(
            &r.time(),
            &column(r, &Role::Plant.column("y_L"))?,
            &column(r, &Role::Plant.column("z_L"))?,
            &column(r, &Role::Tracker.column("y_L_ref"))?,
            &column(r, &Role::Tracker.column("z_L_ref"))?,
        );
        series.push((e, c));
    }
    let caption = format!(
        "{name}: load position error, plant m_L = {plant_m_l:.3} kg, model m_L = {model_m_l:.3} kg"
    );
    let extent = time_extent(series.iter().map(|(e, _)| e.as_slice()));
    let mut chart = time_chart(&root, &caption, "|p_L - p_L,ref| (m)", extent)?;
    for (e, c) in &series {
        let color = controller_color(*c);
        let rms = super::rms(&e.iter().map(|p| p.1).collect::<Vec<_>>());
        chart
            .draw_series(LineSeries::new(e.iter().copied(), color.stroke_width(2)))?
            .label(format!("{} (RMS {rms:.4} m)", label(*c)))
            .legend(move |(x, y)| line_legend(x, y, color));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

/// Colours of the progression's stages, in [`super::progression::STAGES`]' order.
const STAGE_COLORS: [RGBColor; 3] = [
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

/// What a stage gives the figure: every obstacle, the planned path and the flown paths of
/// the quadrotor's centre.
pub struct StagePaths {
    pub stage: String,
    pub obstacles: Vec<Vec<[f64; 2]>>,
    pub world: [[f64; 2]; 2],
    pub planned: Vec<[f64; 2]>,
    pub flown: Vec<(Controller, Vec<[f64; 2]>)>,
}

/// The progression: each stage's obstacles (outlined in its colour, filled once: the stages
/// may narrow the window differently), its planned path of the quadrotor's centre (solid)
/// and its flown ones (LQR dashed, MPC dotted), in a world box holding every stage's.
pub fn progression_figure(path: &Path, stages: &[StagePaths]) -> Result<(), ExperimentError> {
    progression_inner(path, stages).map_err(|e| figure_error(path, e))
}

fn progression_inner(path: &Path, stages: &[StagePaths]) -> Res {
    let union = |axis: usize| {
        stages
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |r, s| {
                [r[0].min(s.world[axis][0]), r[1].max(s.world[axis][1])]
            })
    };
    let ([y0, y1], [z0, z1]) = (union(0), union(1));
    if !(y0 < y1 && z0 < z1) {
        return Err("no stage to draw".into());
    }
    let width = 1100u32;
    let height = ((width as f64 - 90.0) * (z1 - z0) / (y1 - y0) + 110.0).clamp(300.0, 1100.0);
    let root = BitMapBackend::new(path, (width, height as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "The paper's progression on the window: planned (solid) and flown paths of the quadrotor",
            (FONT, 22),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(y0..y1, z0..z1)?;
    chart
        .configure_mesh()
        .x_desc("y (m)")
        .y_desc("z (m)")
        .label_style((FONT, 16))
        .draw()?;
    for (i, stage) in stages.iter().enumerate() {
        let color = STAGE_COLORS[i % STAGE_COLORS.len()];
        for obstacle in &stage.obstacles {
            let v: Vec<(f64, f64)> = obstacle.iter().map(|p| (p[0], p[1])).collect();
            let mut closed = v.clone();
            closed.extend(v.first().copied());
            chart.draw_series(std::iter::once(Polygon::new(
                v,
                OBSTACLE.mix(0.25).filled(),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                closed,
                color.stroke_width(2),
            )))?;
        }
    }
    for (i, stage) in stages.iter().enumerate() {
        let color = STAGE_COLORS[i % STAGE_COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                stage.planned.iter().map(|p| (p[0], p[1])),
                color.stroke_width(3),
            ))?
            .label(format!("{}: planned", stage.stage))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
        for (controller, flown) in &stage.flown {
            let points = flown.iter().map(|p| (p[0], p[1]));
            let (dash, gap) = match controller {
                Controller::Lqr => (8, 4),
                Controller::Mpc => (2, 3),
            };
            chart
                .draw_series(DashedLineSeries::new(
                    points,
                    dash,
                    gap,
                    color.mix(0.8).stroke_width(1),
                ))?
                .label(format!("{}: flown, {}", stage.stage, label(*controller)))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.mix(0.8).stroke_width(1))
                });
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present()?;
    Ok(())
}
