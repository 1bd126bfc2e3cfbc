//! The flights' animations (GIF, 10 frames per second of flight): the obstacles, the
//! reference, the flown load path so far, the link and both bodies at each frame.

use std::path::Path;

use plotters::prelude::*;
use quadload_master::SimulationResult;
use quadload_planner::scenario::Scenario;
use quadload_reference::Reference;

use super::figures::{
    closed, controller_color, draw_obstacles, figure_error, label, world_size, Res, LQR_COLOR,
    MPC_COLOR,
};
use crate::closed_loop::Controller;
use crate::error::ExperimentError;
use crate::font::FONT;

/// An animated GIF of one closed-loop flight (10 frames per second of flight).
pub fn animation(
    path: &Path,
    scenario: &Scenario,
    reference: &Reference,
    r: &SimulationResult,
    controller: Controller,
    experiment: &str,
) -> Result<(), ExperimentError> {
    animation_inner(path, scenario, reference, r, controller, experiment)
        .map_err(|e| figure_error(path, e))
}

fn animation_inner(
    path: &Path,
    scenario: &Scenario,
    reference: &Reference,
    r: &SimulationResult,
    controller: Controller,
    experiment: &str,
) -> Res {
    let (w, h) = world_size(scenario, 480);
    let root = BitMapBackend::gif(path, (w, h), 100)?.into_drawing_area();
    let states = super::flown_states(r)?;
    let time = r.time();
    let every = ((0.1 / super::STEP).round() as usize).max(1);
    let [y0, y1] = scenario.bounds.world_y;
    let [z0, z1] = scenario.bounds.world_z;
    let color = controller_color(controller);
    for k in (0..states.len()).step_by(every) {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{} {experiment} {}: t = {:.1} s",
                    scenario.name,
                    label(controller),
                    time[k]
                ),
                (FONT, 16),
            )
            .margin(6)
            .x_label_area_size(28)
            .y_label_area_size(36)
            .build_cartesian_2d(y0..y1, z0..z1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("y (m)")
            .y_desc("z (m)")
            .label_style((FONT, 11))
            .draw()?;
        draw_obstacles(&mut chart, scenario)?;
        chart.draw_series(LineSeries::new(
            reference.states.iter().map(|x| (x[0], x[1])),
            BLACK.mix(0.5),
        ))?;
        chart.draw_series(LineSeries::new(
            states[..=k].iter().map(|x| (x[0], x[1])),
            color,
        ))?;
        let x = &states[k];
        let (a, b) = scenario.world().link_segment(x);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(a[0], a[1]), (b[0], b[1])],
            BLACK,
        )))?;
        chart.draw_series(std::iter::once(Polygon::new(
            closed(&scenario.world().quad_polygon(x)),
            MPC_COLOR.filled(),
        )))?;
        chart.draw_series(std::iter::once(Polygon::new(
            closed(&scenario.world().load_polygon(x)),
            LQR_COLOR.filled(),
        )))?;
        root.present()?;
    }
    Ok(())
}
