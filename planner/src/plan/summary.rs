//! What a plan reports: every start as `plan.json` lists it ([`StartReport`]), the chosen
//! plan's figures and its independent check ([`PlanSummary`]), and why a plan is not accepted
//! ([`PlanSummary::rejection`]).

use serde::Serialize;

use quadload_physics::Link;

use crate::verify::{Acceptance, Verification};

/// One warm start and how it ended, as `plan.json` lists it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StartReport {
    /// 0-based; the order in which starts are tried.
    pub index: usize,
    /// `"waypoints"` (the scenario's) or `"search"`.
    pub source: String,
    /// The homotopy class of the route ([`search::Route::signature`]).
    pub signature: String,
    /// Length of the route (m, configuration metric of the search; positions only for
    /// the scenario's waypoints).
    pub route_length: f64,
    /// IPOPT's status, `"Skipped"` (route too long) or `"Failed"` (see `message`).
    pub status: String,
    /// Optimal and verified (no [`PlanSummary::rejection`]).
    pub accepted: bool,
    /// Why the start was skipped, failed or rejected.
    pub message: Option<String>,
    pub objective: Option<f64>,
    pub final_time: Option<f64>,
    pub iterations: Option<usize>,
    pub solve_seconds: Option<f64>,
    /// IPOPT solves of the start: 1, and one more per repair round.
    pub solves: Option<usize>,
    /// What each repair round backed off ([`crate::repair`]): the shortfalls found on the
    /// solve before it, in the world's words.
    pub repairs: Vec<String>,
    /// The plan written (the accepted start of lowest objective).
    pub chosen: bool,
}

/// A solved (or failed) plan with everything the report needs.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary {
    pub scenario: String,
    pub scenario_hash: String,
    pub status: String,
    pub optimal: bool,
    pub iterations: usize,
    pub solve_seconds: f64,
    pub warm_start_seconds: f64,
    pub objective: f64,
    pub final_time: f64,
    pub knots: usize,
    pub variables: usize,
    pub constraints: usize,
    /// Integration scheme of the dynamics constraints.
    pub scheme: String,
    /// IPOPT solves: 1, and one more per repair round ([`crate::repair`]).
    pub solves: usize,
    /// What each repair round backed off (see [`StartReport::repairs`]).
    pub repairs: Vec<String>,
    /// Why IPOPT did not reach an optimal solution, in the world's terms; for an optimal plan
    /// the independent check finds short, why the repair stopped (see
    /// [`crate::solve::Solved::diagnosis`]); `None` otherwise.
    pub diagnosis: Option<String>,
    /// What the verified plan must show to be accepted ([`PlanSummary::rejection`]).
    pub acceptance: Acceptance,
    /// The margins beyond `d_min` and `T_min` the plan keeps (in `acceptance` already).
    pub margins: crate::robust::PlanMargins,
    /// The disturbance envelope the margins were picked for, when they were.
    pub envelope: Option<crate::robust::Envelope>,
    pub verification: Verification,
    /// Every warm start tried, in order; the fields above are those of the chosen one.
    pub starts: Vec<StartReport>,
    /// Child processes used at a time (0: solved in-process).
    pub workers: usize,
    /// Wall time of the whole planning (search, every start, verification) (s).
    pub wall_seconds: f64,
}

impl PlanSummary {
    /// Why a solved plan of the quadrotor with a load is not accepted as a reference, if it
    /// is not.
    pub fn rejection(&self, link: Link) -> Option<String> {
        self.rejection_with(link == Link::Cable)
    }

    /// Why a solved plan is not accepted as a reference, if it is not: the
    /// [`Acceptance`] limits (a cable has a minimum tension there) and no slack cable.
    pub fn rejection_of(&self) -> Option<String> {
        self.rejection_with(self.acceptance.t_min.is_some())
    }

    fn rejection_with(&self, cable: bool) -> Option<String> {
        let why = self.limit_missed(cable)?;
        Some(match (&self.diagnosis, self.optimal) {
            // An optimal plan's diagnosis says why the repair stopped short of the limit.
            (Some(stopped), true) => format!("{why} ({stopped})"),
            _ => why,
        })
    }

    fn limit_missed(&self, cable: bool) -> Option<String> {
        let verification = &self.verification;
        if !self.optimal {
            return Some(format!(
                "IPOPT did not reach an optimal solution (status {}, {} iterations){}",
                self.status,
                self.iterations,
                self.diagnosis
                    .as_ref()
                    .map(|why| format!(": {why}"))
                    .unwrap_or_default()
            ));
        }
        let limits = &self.acceptance;
        let tol = limits.tolerance;
        if let Some(closest) = &verification.clearance_at_knots {
            let bound = limits.min_clearance_at_knots + limits.margin_named(&closest.body);
            if closest.distance < bound - tol {
                return Some(format!(
                    "at a knot the {} is {:.4} m from \"{}\" (t = {:.3} s), less than d_min + margin = {} m",
                    closest.body, closest.distance, closest.obstacle, closest.time, bound
                ));
            }
        }
        if let Some(closest) = &verification.clearance_between_knots {
            let bound = limits.min_clearance_between_knots + limits.margin_named(&closest.body);
            if closest.distance < bound - tol {
                return Some(format!(
                    "between knots the {} comes {:.4} m from \"{}\" (t = {:.3} s), less than d_min / 2 + margin = {} m",
                    closest.body, closest.distance, closest.obstacle, closest.time, bound
                ));
            }
        }
        let excess = verification
            .world_excess_at_knots
            .max(verification.world_excess_between_knots);
        if excess > tol {
            return Some(format!(
                "a body sticks {excess:.4} m out of the world box (bounds.world)"
            ));
        }
        if verification.max_pitch_between_knots > limits.phi_q_max * (1.0 + tol) {
            return Some(format!(
                "the pitch reaches {:.4} rad between knots, beyond phi_Q_max = {} rad",
                verification.max_pitch_between_knots, limits.phi_q_max
            ));
        }
        if verification.max_pitch_rate_between_knots > limits.dphi_q_max * (1.0 + tol) {
            return Some(format!(
                "the pitch rate reaches {:.4} rad/s between knots, beyond dphi_Q_max = {} rad/s",
                verification.max_pitch_rate_between_knots, limits.dphi_q_max
            ));
        }
        if let Some(t_min) = limits.t_min {
            let least = verification
                .min_tension_at_knots
                .min(verification.min_tension_between_knots);
            if least < t_min * (1.0 - tol) {
                let when =
                    if verification.min_tension_at_knots < verification.min_tension_between_knots {
                        "at a knot".to_string()
                    } else {
                        format!("at t = {:.3} s", verification.min_tension_time)
                    };
                return Some(format!(
                    "the cable tension falls to {least:.4e} N {when}, below T_min = {t_min:.4e} N"
                ));
            }
        }
        if verification.goal_error > 1e-6 {
            return Some(format!(
                "the goal is missed by {:.3e}",
                verification.goal_error
            ));
        }
        if cable
            && (verification.slack_between_knots || verification.min_tension_between_knots <= 0.0)
        {
            return Some(format!(
                "the cable would go slack between knots (minimum tension {:.3e} N)",
                verification.min_tension_between_knots
            ));
        }
        None
    }
}
