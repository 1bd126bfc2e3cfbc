//! The integrator tolerance of a plant FMU, shared by every plant: its `rtol` parameter,
//! overridden by the tolerance the host gives `fmi2SetupExperiment`.
//!
//! What must hold: a tolerance in force is a number in `(0, 1)`; the host's is refused in
//! `fmi2SetupExperiment`, the call that was wrong, and keeps the instance as it was; the
//! parameter is range-checked by the export layer (its declared `min`/`max`) and checked
//! again when a flight starts or a state is restored, so no integrator ever runs with
//! anything else.

use crate::error::ModelError;

/// The `rtol` parameter and the experiment's tolerance of one instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// The `rtol` parameter.
    pub parameter: f64,
    /// The tolerance of `fmi2SetupExperiment`, when the host defined one.
    pub experiment: Option<f64>,
}

impl Tolerance {
    /// The parameter's start value, no experiment.
    pub fn new(parameter: f64) -> Self {
        Self {
            parameter,
            experiment: None,
        }
    }

    /// The tolerance in force: the experiment's, else the parameter.
    pub fn in_force(&self) -> f64 {
        self.experiment.unwrap_or(self.parameter)
    }

    /// Where the tolerance in force comes from, for the log.
    pub fn source(&self) -> &'static str {
        if self.experiment.is_some() {
            "fmi2SetupExperiment"
        } else {
            "the rtol parameter"
        }
    }

    /// Keeps the host's tolerance if it is one.
    pub fn set_experiment(&mut self, tolerance: Option<f64>) -> Result<(), ModelError> {
        if let Some(tolerance) = tolerance {
            checked(tolerance).map_err(ModelError::Invalid)?;
        }
        self.experiment = tolerance;
        Ok(())
    }

    /// The tolerance in force, checked.
    pub fn checked(&self) -> Result<f64, ModelError> {
        checked(self.in_force()).map_err(ModelError::Invalid)
    }

    /// Why a restored tolerance is not one the calls could have set, naming it.
    pub fn restored_error(&self) -> Option<String> {
        if let Some(Err(e)) = self.experiment.map(checked) {
            return Some(format!("the experiment's {e}"));
        }
        checked(self.parameter).err().map(|e| format!("rtol: {e}"))
    }
}

fn checked(tolerance: f64) -> Result<f64, String> {
    if tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
        Ok(tolerance)
    } else {
        Err(format!(
            "integrator tolerance {tolerance} must be a number in (0, 1)"
        ))
    }
}

/// The first of `values` that is not a finite number, with its name (`names` in step).
pub fn first_non_finite<'a>(names: &[&'a str], values: &[f64]) -> Option<(&'a str, f64)> {
    names
        .iter()
        .zip(values)
        .find(|(_, v)| !v.is_finite())
        .map(|(name, v)| (*name, *v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_experiment_overrides_the_parameter_and_a_bad_one_changes_nothing() {
        let mut t = Tolerance::new(1e-8);
        assert_eq!((t.in_force(), t.source()), (1e-8, "the rtol parameter"));
        t.set_experiment(Some(1e-6)).unwrap();
        assert_eq!((t.in_force(), t.source()), (1e-6, "fmi2SetupExperiment"));
        for bad in [0.0, 1.0, -1e-6, f64::NAN, f64::INFINITY] {
            let e = t.set_experiment(Some(bad)).unwrap_err().to_string();
            assert!(e.contains("must be a number in (0, 1)"), "{e}");
            assert_eq!(t.in_force(), 1e-6, "a refused tolerance is not kept");
        }
        t.set_experiment(None).unwrap();
        assert_eq!(t.in_force(), 1e-8);
        assert_eq!(t.restored_error(), None);
        t.parameter = 2.0;
        assert_eq!(
            t.restored_error().as_deref(),
            Some("rtol: integrator tolerance 2 must be a number in (0, 1)")
        );
        assert!(t.checked().is_err());
        t.experiment = Some(0.0);
        assert!(t.restored_error().unwrap().starts_with("the experiment's"));
    }

    #[test]
    fn the_first_non_finite_value_is_named() {
        let names = ["a", "b", "c"];
        assert_eq!(first_non_finite(&names, &[1.0, 2.0, 3.0]), None);
        let found = first_non_finite(&names, &[1.0, f64::NAN, f64::INFINITY]);
        assert!(matches!(found, Some(("b", v)) if v.is_nan()));
    }
}
