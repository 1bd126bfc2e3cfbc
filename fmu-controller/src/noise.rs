//! Measurement noise: what the tracker adds to the measured state at each sample before the
//! observer and the control law see it (robustness campaigns sweep it).
//!
//! What must hold:
//! - the noise of state `i` at sample `k` is a pure function of `(seed, k, i)`: a counter-based
//!   generator (SplitMix64's finalizer over the three, then Box-Muller), no generator state,
//!   so repeated runs, `fmi2Reset` and a restored FMU state (which keeps the sample index)
//!   give the same noise to the bit, and a sample computed again from a new measurement at
//!   the same instant gets the same noise too (the generator is `quadload-noise`'s, the
//!   sensors' too);
//! - each state's standard deviation is its kind's: positions (the tracked point's `y`, `z`),
//!   angles (the other configuration coordinates), velocities (the tracked point's rates) and
//!   rates (the others), read from the vehicle's [`Vehicle::TRACKED`] and
//!   [`Vehicle::KINEMATIC`], not from its state names;
//! - a zero standard deviation leaves the measurement as it is, to the bit (the noise is not
//!   even drawn), so all four zero is the controller without noise.

use nalgebra::SVector;
use quadload_physics::vehicle::{tracked_rates, Vehicle};
// The trackers' draws are the sensors' generator: one counter-based stream for the project.
pub use quadload_noise::standard_normal;
use thiserror::Error;

/// The kinds of measured states, each with its own standard deviation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Position,
    Angle,
    Velocity,
    Rate,
}

impl Kind {
    pub const ALL: [Kind; 4] = [Kind::Position, Kind::Angle, Kind::Velocity, Kind::Rate];

    /// The parameter of the tracker descriptions that holds this kind's standard deviation.
    pub fn parameter(self) -> &'static str {
        match self {
            Kind::Position => "sigma_position",
            Kind::Angle => "sigma_angle",
            Kind::Velocity => "sigma_velocity",
            Kind::Rate => "sigma_rate",
        }
    }

    /// The kind of state `i` of vehicle `V`.
    pub fn of<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(i: usize) -> Kind {
        if V::TRACKED.contains(&i) {
            Kind::Position
        } else if V::KINEMATIC.iter().any(|&(q, _)| q == i) {
            Kind::Angle
        } else if tracked_rates::<V, NX, NU>().is_some_and(|r| r.contains(&i)) {
            Kind::Velocity
        } else {
            Kind::Rate
        }
    }
}

/// A noise parameter that no measurement noise can have.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum NoiseError {
    /// A standard deviation that is negative or not finite.
    #[error("{} = {value}: a standard deviation must be a finite number >= 0", .kind.parameter())]
    Deviation { kind: Kind, value: f64 },
}

/// The noise parameters of one tracker.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviations, in the order of [`Kind::ALL`].
    pub sigma: [f64; 4],
    pub seed: i32,
}

impl MeasurementNoise {
    pub fn sigma_mut(&mut self, kind: Kind) -> &mut f64 {
        &mut self.sigma[kind as usize]
    }

    pub fn sigma(&self, kind: Kind) -> f64 {
        self.sigma[kind as usize]
    }

    /// The first standard deviation that is negative or not finite.
    pub fn validate(&self) -> Result<(), NoiseError> {
        for kind in Kind::ALL {
            let value = self.sigma(kind);
            if !(value.is_finite() && value >= 0.0) {
                return Err(NoiseError::Deviation { kind, value });
            }
        }
        Ok(())
    }

    /// The measurement `x` at sample `sample` as the controller takes it: each state plus its
    /// kind's standard deviation times [`standard_normal`]`(seed, sample, i)`.
    pub fn measured<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        sample: usize,
        x: &SVector<f64, NX>,
    ) -> SVector<f64, NX> {
        SVector::from_fn(|i, _| {
            let sigma = self.sigma(Kind::of::<V, NX, NU>(i));
            if sigma == 0.0 {
                x[i]
            } else {
                x[i] + sigma * standard_normal(self.seed, sample as u64, i as u64)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadload_physics::quadrotor::QuadrotorParams;
    use quadload_physics::Params;

    #[test]
    fn the_generator_is_standard_normal() {
        let n = 200_000u64;
        let draws: Vec<f64> = (0..n).map(|k| standard_normal(7, k / 8, k % 8)).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let variance = draws.iter().map(|d| (d - mean) * (d - mean)).sum::<f64>() / n as f64;
        // Standard errors: 1 / sqrt(n) = 0.0022 for the mean, about 0.3 % for the deviation.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!(
            (variance.sqrt() - 1.0).abs() < 0.01,
            "std {}",
            variance.sqrt()
        );
        let beyond = |c: f64| draws.iter().filter(|d| d.abs() > c).count() as f64 / n as f64;
        // P(|Z| > 1) = 0.3173, P(|Z| > 2) = 0.0455, P(|Z| > 3) = 0.0027.
        assert!((beyond(1.0) - 0.3173).abs() < 0.005);
        assert!((beyond(2.0) - 0.0455).abs() < 0.002);
        assert!((beyond(3.0) - 0.0027).abs() < 0.0006);
        // Neighbouring samples and states are uncorrelated.
        let lag: f64 = (0..n as usize - 8)
            .map(|k| draws[k] * draws[k + 8])
            .sum::<f64>()
            / n as f64;
        let next: f64 = (0..n as usize - 1)
            .map(|k| draws[k] * draws[k + 1])
            .sum::<f64>()
            / n as f64;
        assert!(lag.abs() < 0.01 && next.abs() < 0.01, "{lag} {next}");
    }

    #[test]
    fn the_noise_is_a_function_of_seed_sample_and_state_alone() {
        assert_eq!(
            standard_normal(3, 10, 2).to_bits(),
            standard_normal(3, 10, 2).to_bits()
        );
        let a: Vec<f64> = (0..100).map(|k| standard_normal(1, k, 0)).collect();
        let b: Vec<f64> = (0..100).map(|k| standard_normal(2, k, 0)).collect();
        let c: Vec<f64> = (0..100).map(|k| standard_normal(-1, k, 0)).collect();
        assert!(a.iter().zip(&b).all(|(x, y)| x != y));
        assert!(a.iter().zip(&c).all(|(x, y)| x != y));
        assert_ne!(standard_normal(1, 5, 0), standard_normal(1, 5, 1));
    }

    #[test]
    fn states_have_the_kind_of_their_role() {
        use quadload_physics::taut::idx;
        let load = [
            (idx::Y_L, Kind::Position),
            (idx::Z_L, Kind::Position),
            (idx::PHI_L, Kind::Angle),
            (idx::PHI_Q, Kind::Angle),
            (idx::DY_L, Kind::Velocity),
            (idx::DZ_L, Kind::Velocity),
            (idx::DPHI_L, Kind::Rate),
            (idx::DPHI_Q, Kind::Rate),
        ];
        for (i, kind) in load {
            assert_eq!(
                Kind::of::<Params, 8, 2>(i),
                kind,
                "{}",
                Params::STATE_NAMES[i]
            );
        }
        let plain = [
            Kind::Position,
            Kind::Position,
            Kind::Angle,
            Kind::Velocity,
            Kind::Velocity,
            Kind::Rate,
        ];
        for (i, kind) in plain.into_iter().enumerate() {
            assert_eq!(
                Kind::of::<QuadrotorParams, 6, 2>(i),
                kind,
                "{}",
                QuadrotorParams::STATE_NAMES[i]
            );
        }
    }

    #[test]
    fn zero_deviations_leave_the_measurement_to_the_bit_and_others_scale_the_noise() {
        let x = SVector::<f64, 8>::from_fn(|i, _| if i == 3 { -0.0 } else { i as f64 * 0.37 });
        let quiet = MeasurementNoise {
            sigma: [0.0; 4],
            seed: 42,
        };
        let same = quiet.measured::<Params, 8, 2>(17, &x);
        assert!(same
            .iter()
            .zip(x.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        let mut noisy = quiet;
        *noisy.sigma_mut(Kind::Angle) = 0.01;
        let m = noisy.measured::<Params, 8, 2>(17, &x);
        for i in 0..8 {
            let expected = if Kind::of::<Params, 8, 2>(i) == Kind::Angle {
                x[i] + 0.01 * standard_normal(42, 17, i as u64)
            } else {
                x[i]
            };
            assert_eq!(m[i].to_bits(), expected.to_bits());
        }
        assert!(noisy.validate().is_ok());
        *noisy.sigma_mut(Kind::Rate) = -1.0;
        let err = noisy.validate().unwrap_err();
        assert_eq!(
            err,
            NoiseError::Deviation {
                kind: Kind::Rate,
                value: -1.0
            }
        );
        assert!(err.to_string().starts_with("sigma_rate = -1"));
        *noisy.sigma_mut(Kind::Rate) = f64::NAN;
        assert!(noisy
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("sigma_rate = NaN"));
    }
}
