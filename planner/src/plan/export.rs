//! The first NLP a plan solves, exported for another tool (the CasADi comparison under
//! `bench/`): layout, data, bounds, the warm start and the options the planner adds.

use quadload_ipopt::OptionValue;

use crate::plan::{build_nlp, initial_trajectory, nlp_spec, PlanError, PlanOptions};
use crate::scenario::Scenario;

/// Everything needed to rebuild the first NLP `plan` solves in another tool (the CasADi
/// comparison under `bench/`): layout, data, bounds and the warm start.
pub fn export_nlp(
    scenario: &Scenario,
    options: &PlanOptions,
) -> Result<serde_json::Value, PlanError> {
    use quadload_ipopt::Problem;
    let spec = nlp_spec(scenario, options.midpoints);
    let initial = initial_trajectory(scenario, &spec)?;
    let nlp = build_nlp(scenario, &spec, &initial, options.prune_distance);
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (mut xl, mut xu, mut gl, mut gu) = (
        vec![f64::NEG_INFINITY; n],
        vec![f64::INFINITY; n],
        vec![0.0; m],
        vec![0.0; m],
    );
    nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let finite =
        |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|x| x.clamp(-1e20, 1e20)).collect() };
    let params = &spec.params;
    // The options the planner adds to IPOPT's defaults (the MUMPS ordering), so that the other
    // tool can be given the same.
    let extra: serde_json::Map<String, serde_json::Value> = options
        .ipopt
        .extra
        .iter()
        .map(|(name, value)| {
            let value = match value {
                OptionValue::Int(i) => serde_json::json!(i),
                OptionValue::Num(x) => serde_json::json!(x),
                OptionValue::Str(s) => serde_json::json!(s),
            };
            (name.clone(), value)
        })
        .collect();
    let blocks: Vec<serde_json::Value> = nlp
        .dual_blocks()
        .map(|(knots, body, obstacle, lambda, mu)| {
            let body_spec = &spec.bodies[body];
            let obstacle_spec = &spec.obstacles[obstacle];
            serde_json::json!({
                "knots": knots,
                "body": body_spec.kind.name(),
                "G": body_spec.g_matrix, "g": body_spec.g_vector, "A": obstacle_spec.a, "b": obstacle_spec.b,
                "lambda": lambda, "mu": mu,
            })
        })
        .collect();
    Ok(serde_json::json!({
        "scenario": scenario.name,
        "n": spec.n,
        "layout": { "x0": nlp.layout.x0, "u0": nlp.layout.u0, "duals0": nlp.layout.duals0, "n_vars": n },
        "rows": { "dynamics": nlp.rows.dynamics, "path": nlp.rows.path, "n_path": nlp.rows.n_path,
                  "world": nlp.rows.world, "n_world": nlp.rows.n_world, "obca": nlp.rows.obca, "m": m },
        "params": { "m_Q": params.m_q, "m_L": params.m_l, "l": params.l, "J_Q": params.j_q, "l_Q": params.l_q, "g": params.g },
        "q1": spec.q1, "q2": spec.q2, "R": spec.r,
        "hover": quadload_physics::taut::hover_input(params).as_slice(),
        "substeps": crate::nlp::SUBSTEPS,
        "blocks": blocks,
        "z0": nlp.initial(),
        "xl": finite(xl), "xu": finite(xu), "gl": finite(gl), "gu": finite(gu),
        "ipopt": { "tol": scenario.solver.tol, "max_iter": scenario.solver.max_iter, "mu_strategy": "adaptive", "linear_solver": "mumps",
                   "extra": extra },
    }))
}
