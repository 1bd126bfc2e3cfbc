//! Margins a plan keeps beyond the scenario's limits, and the rule that picks them from a
//! disturbance envelope (issue 27).
//!
//! A minimum-time plan flies every body exactly `d_min` from the obstacles and the cable at
//! `T_min`, so any disturbance eats into nothing. [`PlanMargins`] asks the NLP, its repair
//! and the acceptance for `d_min + clearance` at the knots (`d_min / 2 + clearance` between
//! them) and for `T_min + tension`; zero margins are the plain problem, bit for bit.
//!
//! [`Envelope::margins`] is the rule, derived from the physics (not from a campaign):
//!
//! - **gust**: a force of peak `F` along the `1 - cos` profile of duration `tau` on the load,
//!   which hangs from the quadrotor on a cable of length `l`. With the tracker holding the
//!   quadrotor on its reference, the load is a pendulum of length `l` about it,
//!   `x'' + omega^2 x = f(t) / m_L`, `omega = sqrt(g / l)`; its largest excursion from rest
//!   under the pulse ([`pendulum_excursion`]: integrated through the pulse, then the free
//!   swing's amplitude `sqrt(x^2 + (v / omega)^2)`) is the clearance the gust takes. For a
//!   short pulse it is the impulse's `F tau / (2 m_L omega)`; a slow one approaches the
//!   static deflection `F / (m_L omega^2)`. A pivot free to move would swing less (the
//!   quadrotor takes part of the impulse): the fixed pivot is the conservative case.
//! - **noise**: the tracker flies on the estimate, so a body is where the estimate says
//!   within its error; the estimator's position error is at most the sensor's own deviation
//!   (`noise * sigma_position`: it filters one reading with the model and the others), and
//!   [`NOISE_SIGMAS`] of it are kept.
//! - the **clearance margins**: the load and the link (whose load end swings with the
//!   load) keep the sum of both (the worst case of both at once); the quadrotor, which the
//!   tracker holds on its reference in this model, keeps the noise band alone;
//! - the **tension margin** is the gust's force component along the cable at worst: a gust
//!   pushing the load towards the quadrotor takes that much tension off the cable. The
//!   direction of a gust is not part of the envelope, so the whole `F` is kept.

use quadload_physics::bodies::BodyKind;
use serde::{Deserialize, Serialize};

/// Standard deviations of the estimator's position error the clearance margin keeps.
pub const NOISE_SIGMAS: f64 = 3.0;
/// The sensor's position deviation at noise level 1 (m), the sweeps' default
/// (`scenarios/sweeps/README.md`, `[noise] position`).
pub const DEFAULT_SIGMA_POSITION: f64 = 0.01;
/// A gust's default duration (s), the sweeps' default `[gust] duration`.
pub const DEFAULT_GUST_DURATION: f64 = 0.5;
/// The largest clearance margin accepted (m): the NLP's collision rows are kept where a body
/// comes within 1 m of an obstacle on the warm start, and a margin near that would reach
/// obstacles whose rows were pruned.
pub const MAX_CLEARANCE_MARGIN: f64 = 0.5;

/// Margins beyond the scenario's limits (see the module documentation). Zero: the plain
/// minimum-time problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanMargins {
    /// Extra clearance of every body from every obstacle (m, `>= 0`), unless the body has
    /// its own below.
    pub clearance: f64,
    /// The quadrotor's own extra clearance (m), instead of `clearance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadrotor: Option<f64>,
    /// The load's own extra clearance (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<f64>,
    /// The link's (cable's) own extra clearance (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<f64>,
    /// Extra minimum cable tension (N, `>= 0`; 0 for a rod or a vehicle without a cable).
    pub tension: f64,
}

impl PlanMargins {
    /// The extra clearance `body` keeps.
    pub fn of(&self, body: BodyKind) -> f64 {
        match body {
            BodyKind::Quadrotor => self.quadrotor,
            BodyKind::Load => self.load,
            BodyKind::Link => self.link,
        }
        .unwrap_or(self.clearance)
    }

    /// The least extra clearance over `bodies` (what the warm-start search keeps).
    pub fn least(&self, bodies: impl IntoIterator<Item = BodyKind>) -> f64 {
        bodies
            .into_iter()
            .map(|b| self.of(b))
            .fold(f64::INFINITY, f64::min)
            .min(self.clearance)
    }

    /// The margin of one body set by name (`quadrotor`, `load`, `link`).
    pub fn set_body(&mut self, body: BodyKind, margin: f64) {
        match body {
            BodyKind::Quadrotor => self.quadrotor = Some(margin),
            BodyKind::Load => self.load = Some(margin),
            BodyKind::Link => self.link = Some(margin),
        }
    }

    /// Every margin times `factor` (the Pareto figure's 0.5x, 1x, 1.5x).
    pub fn scaled(self, factor: f64) -> Self {
        Self {
            clearance: self.clearance * factor,
            quadrotor: self.quadrotor.map(|m| m * factor),
            load: self.load.map(|m| m * factor),
            link: self.link.map(|m| m * factor),
            tension: self.tension * factor,
        }
    }

    /// `true` for the plain problem.
    pub fn is_zero(&self) -> bool {
        *self == Self::default()
            || (self.tension == 0.0 && BodyKind::ALL.iter().all(|b| self.of(*b) == 0.0))
    }
}

/// The disturbances a plan is to withstand.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// Peak of the `1 - cos` gust force on the load (N, `>= 0`).
    pub gust: f64,
    /// The gust's duration (s, `> 0`).
    pub gust_duration: f64,
    /// The sensor's noise level (`>= 0`; 1: `sigma_position`).
    pub noise: f64,
    /// The sensor's position deviation at noise level 1 (m, `> 0`).
    pub sigma_position: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            gust: 0.0,
            gust_duration: DEFAULT_GUST_DURATION,
            noise: 0.0,
            sigma_position: DEFAULT_SIGMA_POSITION,
        }
    }
}

/// What the rule needs of the vehicle with a load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    /// Cable length (m).
    pub l: f64,
    /// Load mass (kg).
    pub m_l: f64,
    /// Gravity (m/s^2).
    pub g: f64,
}

/// How the rule came to its margins, for `plan.json` and the report.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RuleParts {
    /// The load's excursion under the gust (m).
    pub gust_excursion: f64,
    /// `NOISE_SIGMAS * noise * sigma_position` (m).
    pub noise_band: f64,
    pub margins: PlanMargins,
}

impl Envelope {
    /// The margins the rule picks for a load of `pendulum` (module documentation).
    pub fn margins(&self, pendulum: Pendulum) -> RuleParts {
        let gust_excursion = pendulum_excursion(self.gust, self.gust_duration, pendulum);
        let noise_band = NOISE_SIGMAS * self.noise * self.sigma_position;
        RuleParts {
            gust_excursion,
            noise_band,
            margins: PlanMargins {
                clearance: noise_band,
                quadrotor: None,
                load: Some(gust_excursion + noise_band),
                link: Some(gust_excursion + noise_band),
                tension: self.gust,
            },
        }
    }

    /// Parses `gust=0.2,noise=1[,duration=0.5][,sigma_position=0.01]`; the error says
    /// which item is wrong and what was expected.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut envelope = Envelope::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| format!("{item:?} is not NAME=VALUE"))?;
            let value: f64 = value
                .trim()
                .parse()
                .map_err(|_| format!("{name} = {value:?} is not a number"))?;
            let (slot, positive) = match name.trim() {
                "gust" => (&mut envelope.gust, false),
                "noise" => (&mut envelope.noise, false),
                "duration" => (&mut envelope.gust_duration, true),
                "sigma_position" => (&mut envelope.sigma_position, true),
                other => {
                    return Err(format!(
                        "unknown item {other:?}: expected gust, noise, duration, sigma_position"
                    ))
                }
            };
            let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if !ok {
                return Err(format!(
                    "{name} = {value} is not a finite number {}",
                    if positive { "> 0" } else { ">= 0" }
                ));
            }
            *slot = value;
        }
        Ok(envelope)
    }
}

/// Largest `|x|` of `x'' + omega^2 x = f(t) / m_L` from rest, `f` the `1 - cos` pulse of
/// peak `force` and length `duration`, `omega = sqrt(g / l)`: integrated through the pulse
/// (classic RK4, 2000 steps: the equation is linear and smooth), the largest value over the
/// pulse and the free swing's amplitude after it. Without gravity (`omega = 0`) nothing
/// restores the load, and the excursion is unbounded: infinite.
pub fn pendulum_excursion(force: f64, duration: f64, pendulum: Pendulum) -> f64 {
    if force == 0.0 {
        return 0.0;
    }
    let omega2 = pendulum.g / pendulum.l;
    if omega2 <= 0.0 {
        return f64::INFINITY;
    }
    let accel = |t: f64, x: f64| {
        let s = (t / duration).clamp(0.0, 1.0);
        force * 0.5 * (1.0 - (std::f64::consts::TAU * s).cos()) / pendulum.m_l - omega2 * x
    };
    const STEPS: usize = 2000;
    let h = duration / STEPS as f64;
    let (mut x, mut v, mut largest) = (0.0_f64, 0.0_f64, 0.0_f64);
    for i in 0..STEPS {
        let t = i as f64 * h;
        let (k1x, k1v) = (v, accel(t, x));
        let (k2x, k2v) = (v + 0.5 * h * k1v, accel(t + 0.5 * h, x + 0.5 * h * k1x));
        let (k3x, k3v) = (v + 0.5 * h * k2v, accel(t + 0.5 * h, x + 0.5 * h * k2x));
        let (k4x, k4v) = (v + h * k3v, accel(t + h, x + h * k3x));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        largest = largest.max(x.abs());
    }
    largest.max((x * x + v * v / omega2).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOAD: Pendulum = Pendulum {
        l: 1.0,
        m_l: 0.08,
        g: 9.81,
    };

    /// The residual swing of an undamped oscillator after a pulse is `|F(omega)| / (m
    /// omega)`, `F(omega)` the pulse's Fourier transform: for the `1 - cos` pulse,
    /// `(F tau / 2) |sinc(omega tau / 2)| / |1 - (omega tau / 2 pi)^2|`.
    fn residual_amplitude(force: f64, tau: f64, p: Pendulum) -> f64 {
        let omega = (p.g / p.l).sqrt();
        let half = 0.5 * omega * tau;
        let sinc = half.sin() / half;
        let ratio = omega * tau / std::f64::consts::TAU;
        0.5 * force * tau * sinc.abs() / (1.0 - ratio * ratio).abs() / (p.m_l * omega)
    }

    #[test]
    fn excursion_matches_the_pulse_spectrum_over_seeded_pulses() {
        // Short and long pulses, light and heavy loads, short and long cables (seeded).
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15 ^ 2027;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let p = Pendulum {
                l: 0.3 + 2.0 * next(),
                m_l: 0.02 + 0.5 * next(),
                g: 9.81,
            };
            let force = 0.01 + next();
            let omega = (p.g / p.l).sqrt();
            // Pulses shorter than half the period: the excursion is the residual swing's.
            let tau = (0.05 + 0.4 * next()) * std::f64::consts::PI / omega;
            let got = pendulum_excursion(force, tau, p);
            let expected = residual_amplitude(force, tau, p);
            assert!(
                (got - expected).abs() <= 1e-6 * expected,
                "{p:?} F = {force} tau = {tau}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn a_short_pulse_is_an_impulse_and_a_slow_one_a_static_deflection() {
        let omega = (LOAD.g / LOAD.l).sqrt();
        let impulse = pendulum_excursion(0.2, 1e-3, LOAD);
        let expected = 0.2 * 1e-3 / 2.0 / (LOAD.m_l * omega);
        assert!((impulse - expected).abs() < 1e-6 * expected);
        // A pulse 40 periods long: quasi-static, peak deflection F / (m omega^2) at its top.
        let slow = pendulum_excursion(0.2, 40.0 * std::f64::consts::TAU / omega, LOAD);
        let deflection = 0.2 / (LOAD.m_l * omega * omega);
        assert!(
            (slow - deflection).abs() < 0.01 * deflection,
            "{slow} vs {deflection}"
        );
    }

    #[test]
    fn the_rule_on_the_shipped_envelope() {
        let envelope = Envelope::parse("gust=0.3, noise=2").unwrap();
        let parts = envelope.margins(LOAD);
        assert!((parts.noise_band - 0.06).abs() < 1e-12);
        assert!(parts.gust_excursion > 0.25 && parts.gust_excursion < 0.31);
        assert_eq!(parts.margins.tension, 0.3);
        let load = parts.gust_excursion + parts.noise_band;
        assert_eq!(parts.margins.of(BodyKind::Load), load);
        assert_eq!(parts.margins.of(BodyKind::Link), load);
        assert_eq!(parts.margins.of(BodyKind::Quadrotor), parts.noise_band);
        assert_eq!(parts.margins.least(BodyKind::ALL), parts.noise_band);
        assert!(Envelope::default().margins(LOAD).margins.is_zero());
    }

    #[test]
    fn envelope_text_errors_name_the_item() {
        for (text, needle) in [
            ("gust", "not NAME=VALUE"),
            ("gust=x", "gust = \"x\" is not a number"),
            ("gust=-1", "gust = -1 is not a finite number >= 0"),
            ("duration=0", "duration = 0 is not a finite number > 0"),
            ("wind=1", "unknown item \"wind\""),
            ("noise=inf", "noise = inf"),
        ] {
            let error = Envelope::parse(text).unwrap_err();
            assert!(error.contains(needle), "{text}: {error}");
        }
    }
}
