//! Sample instants of a sampled FMU (the sensors and estimators): which sample a
//! communication point is, and which communication steps keep the samples exact.
//!
//! What must hold: communication times drift in floating point, so a time within
//! `1e-9 |t| + 1e-6 period` of a sample instant is that instant; a step shorter than the
//! period must not straddle a sample instant, a longer one must span a whole number of
//! periods (its samples are then taken inside it with the inputs held), as the trackers'
//! rules (`fmu-controller/README.md`).

/// The sample instants `t0 + k period`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    pub t0: f64,
    pub period: f64,
}

impl Clock {
    fn tolerance(&self, t: f64) -> f64 {
        1e-9 * t.abs().max(1.0) + 1e-6 * self.period
    }

    /// The number of the sample at or just before `t` (0 before the first).
    pub fn index(&self, t: f64) -> u64 {
        let s = (t - self.t0) / self.period;
        let k = if (s - s.round()).abs() < 1e-6 {
            s.round()
        } else {
            s.floor()
        };
        if k.is_finite() && k > 0.0 {
            k as u64
        } else {
            0
        }
    }

    pub fn time_of(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.period
    }

    /// Whether `t` is the sample instant [`Clock::index`]`(t)`.
    pub fn at_sample(&self, t: f64) -> bool {
        (t - self.time_of(self.index(t))).abs() <= self.tolerance(t)
    }

    /// The samples a communication step from `t` by `h` takes after its first instant (0
    /// for a step within one period), or why the step would not keep them exact.
    pub fn samples_inside(&self, t: f64, h: f64) -> Result<u64, String> {
        let tol = self.tolerance(t);
        if h < self.period - tol {
            let next = self.time_of(self.index(t) + 1);
            if t + h > next + tol {
                return Err(format!(
                    "the step from t = {t} to {} crosses the sample instant {next}: use a communication step that divides sample_period = {}",
                    t + h,
                    self.period
                ));
            }
            return Ok(0);
        }
        let m = h / self.period;
        if (m - m.round()).abs() > 1e-6 * m.max(1.0) || !self.at_sample(t) {
            return Err(format!(
                "communication step {h} from t = {t} is not a whole number of sample periods ({} s) from a sample instant: the samples could not be taken exactly",
                self.period
            ));
        }
        Ok(m.round() as u64 - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::Clock;

    #[test]
    fn drifting_times_are_their_sample_and_steps_keep_the_samples() {
        let c = Clock {
            t0: 0.0,
            period: 0.01,
        };
        let mut t = 0.0;
        for k in 0..1000 {
            assert_eq!(c.index(t), k);
            assert!(c.at_sample(t));
            t += 0.01;
        }
        assert!(!c.at_sample(0.015));
        assert_eq!(c.samples_inside(0.0, 0.01), Ok(0));
        assert_eq!(c.samples_inside(0.0, 0.005), Ok(0));
        assert_eq!(c.samples_inside(0.005, 0.005), Ok(0));
        assert_eq!(c.samples_inside(0.0, 0.03), Ok(2));
        assert!(c.samples_inside(0.005, 0.01).is_err());
        assert!(c
            .samples_inside(0.0, 0.025)
            .unwrap_err()
            .contains("whole number"));
        assert_eq!(c.index(-1.0), 0);
        assert_eq!(c.index(f64::NAN), 0);
    }
}
