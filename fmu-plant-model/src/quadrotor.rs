//! `QuadrotorPlant.fmu`'s vehicle: the plain planar quadrotor of
//! `quadload_physics::quadrotor` (the paper's first vehicle, without a load), flown by
//! [`SmoothFlight`]; its outputs beyond the state are the collective thrust `F` and the
//! pitching moment `M` of the inputs.

use nalgebra::SVector;
use quadload_fmi_export::{ModelError, Tolerance};
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::quadrotor::{idx, QuadrotorParams};

use crate::quadrotor_description::{BooleanVariable, RealVariable, MODEL, START};
use crate::smooth::SmoothFlight;
use crate::vehicle::{PlantVehicle, Point, RealRole, Setup};

/// The plain quadrotor's outputs beyond its state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadrotorOutput {
    /// `F = F1 + F2`.
    Thrust,
    /// `M = l_Q (F2 - F1)`.
    Moment,
}

impl PlantVehicle<6, 2> for QuadrotorParams {
    const NOUN: &'static str = "quadrotor";
    const INPUTS: &'static [&'static str] = &["F1", "F2"];
    type Inputs = [f64; 2];
    type Output = QuadrotorOutput;
    type Flight = SmoothFlight<6>;
    type Cache = ();

    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn start() -> (Setup<Self>, SVector<f64, 6>, [f64; 2]) {
        let s = START;
        let setup = Setup {
            params: QuadrotorParams {
                m_q: s.m_Q,
                j_q: s.J_Q,
                l_q: s.l_Q,
                g: s.g,
            },
            tolerance: Tolerance::new(s.rtol),
            start_time: 0.0,
        };
        let state = SVector::from([s.y, s.z, s.phi, s.dy, s.dz, s.dphi]);
        (setup, state, [s.F1, s.F2])
    }

    fn real_role(vr: u32) -> Result<RealRole<QuadrotorOutput>, UnknownValueReference> {
        use RealVariable as V;
        Ok(plant_real_roles!(V::try_from(vr)?, V {
            V::Y => RealRole::State(idx::Y),
            V::Z => RealRole::State(idx::Z),
            V::PHI => RealRole::State(idx::PHI),
            V::DY => RealRole::State(idx::DY),
            V::DZ => RealRole::State(idx::DZ),
            V::DPHI => RealRole::State(idx::DPHI),
            V::F => RealRole::Output(QuadrotorOutput::Thrust),
            V::M => RealRole::Output(QuadrotorOutput::Moment),
        }))
    }

    no_integer_or_string_roles!(crate::quadrotor_description);

    fn output(which: QuadrotorOutput, at: &Point<'_, Self, 6, 2>) -> f64 {
        let (f, m) = at.setup.params.thrust_and_moment(at.inputs);
        match which {
            QuadrotorOutput::Thrust => f,
            QuadrotorOutput::Moment => m,
        }
    }

    fn get_boolean(vr: u32, _at: &Point<'_, Self, 6, 2>) -> Result<bool, ModelError> {
        match BooleanVariable::try_from(vr)? {}
    }

    fn set_boolean(vr: u32, _value: bool, _setup: &mut Setup<Self>) -> Result<(), ModelError> {
        match BooleanVariable::try_from(vr)? {}
    }
}

#[cfg(test)]
mod tests {
    use quadload_fmi_export::{Logger, Model};
    use quadload_physics::quadrotor::{idx, QuadrotorParams};

    use crate::quadrotor_description::RealVariable;
    use crate::QuadrotorPlantModel as QuadrotorModel;

    fn flying(edit: impl FnOnce(&mut QuadrotorModel)) -> QuadrotorModel {
        let mut m = QuadrotorModel::with_start_values();
        edit(&mut m);
        m.exit_initialization(&Logger::silent()).unwrap();
        m.do_step(0.0, 0.01, &Logger::silent()).unwrap();
        m
    }

    fn bytes_of(m: &QuadrotorModel) -> Vec<u8> {
        let mut out = Vec::new();
        m.serialize(&mut out);
        out
    }

    /// The message of restoring `m`'s bytes into a fresh instance.
    fn refusal(m: &QuadrotorModel) -> String {
        let mut reader = QuadrotorModel::with_start_values();
        reader
            .deserialize(&bytes_of(m))
            .expect_err("the edited state was accepted")
            .to_string()
    }

    #[test]
    fn a_state_restores_to_the_same_continuation_bit_for_bit() {
        let mut m = flying(|m| {
            m.inputs = [2.0, 2.6];
            m.initial_state[idx::DY] = 0.3;
        });
        let mut restored = QuadrotorModel::with_start_values();
        restored.deserialize(&bytes_of(&m)).unwrap();
        assert_eq!(bytes_of(&restored), bytes_of(&m));
        for k in 1..20 {
            let t = k as f64 * 0.01;
            m.do_step(t, 0.01, &Logger::silent()).unwrap();
            restored.do_step(t, 0.01, &Logger::silent()).unwrap();
        }
        assert_eq!(restored.state(), m.state());
        // Before initialization too.
        let fresh = QuadrotorModel::with_start_values();
        let mut again = flying(|_| {});
        again.deserialize(&bytes_of(&fresh)).unwrap();
        assert!(again.flight.is_none());
        assert_eq!(bytes_of(&again), bytes_of(&fresh));
    }

    #[test]
    fn every_restored_field_is_checked_and_named() {
        let cases: Vec<(QuadrotorModel, &str)> = vec![
            (flying(|_| {}), ""),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.params.m_q = 0.0;
                    m
                },
                "parameter m_Q = 0 is invalid",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.params.j_q = f64::INFINITY;
                    m
                },
                "J_Q = inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.params.l_q = -0.2;
                    m
                },
                "l_Q = -0.2",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.params.g = f64::NAN;
                    m
                },
                "g = NaN",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.tolerance.experiment = Some(2.0);
                    m
                },
                "the experiment's integrator tolerance 2",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.setup.tolerance.parameter = 0.0;
                    m
                },
                "rtol: integrator tolerance 0",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.initial_state[idx::DZ] = f64::NAN;
                    m
                },
                "the initial state dz is NaN",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.inputs[1] = f64::NEG_INFINITY;
                    m
                },
                "the input F2 is -inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.flight.as_mut().unwrap().state_mut()[idx::PHI] = f64::INFINITY;
                    m
                },
                "the state phi is inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    // An integrator that remembers no step size yet is a valid flight.
                    m.flight
                        .as_mut()
                        .unwrap()
                        .solver_mut()
                        .set_next_step_size(None);
                    m
                },
                "",
            ),
        ];
        for (m, message) in cases {
            if message.is_empty() {
                let mut reader = QuadrotorModel::with_start_values();
                assert!(reader.deserialize(&bytes_of(&m)).is_ok());
            } else {
                let err = refusal(&m);
                assert!(
                    err.starts_with("serialized quadrotor state: ") && err.contains(message),
                    "{err:?} lacks {message:?}"
                );
            }
        }
    }

    #[test]
    fn a_bad_flight_byte_a_bad_step_size_and_trailing_bytes_are_refused() {
        let m = flying(|_| {});
        let bytes = bytes_of(&m);
        // The flight byte follows 5 parameters, the optional tolerance, 6 + 2 values.
        let at = 8 * (5 + 1 + 6 + 2);
        assert_eq!(bytes[at], 1);
        let mut reader = QuadrotorModel::with_start_values();
        let mut changed = bytes.clone();
        changed[at] = 2;
        let err = reader.deserialize(&changed).unwrap_err().to_string();
        assert!(err.contains("flight byte 2"), "{err}");
        // The next step size is the last field.
        let step_at = bytes.len() - 8;
        for bad in [-0.01, 0.0, f64::INFINITY] {
            let mut changed = bytes.clone();
            changed[step_at..].copy_from_slice(&f64::to_le_bytes(bad));
            let err = reader.deserialize(&changed).unwrap_err().to_string();
            assert!(err.contains("next step size"), "{bad}: {err}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        let err = reader.deserialize(&longer).unwrap_err().to_string();
        assert!(err.contains("trailing bytes"), "{err}");
        let err = reader
            .deserialize(&bytes[..bytes.len() - 1])
            .unwrap_err()
            .to_string();
        assert!(err.contains("truncated"), "{err}");
        // None of the refusals changed the reader.
        assert!(reader.flight.is_none());
    }

    #[test]
    fn a_refused_parameter_names_itself_and_changes_nothing() {
        let mut m = QuadrotorModel::with_start_values();
        for (vr, name) in [
            (RealVariable::M_Q, "m_Q"),
            (RealVariable::J_Q, "J_Q"),
            (RealVariable::L_Q, "l_Q"),
        ] {
            let err = m
                .set_real(vr.value_reference(), 0.0)
                .unwrap_err()
                .to_string();
            assert_eq!(
                err,
                format!("parameter {name} = 0 is invalid: expected a finite number > 0")
            );
        }
        assert_eq!(*m.params(), QuadrotorParams::default());
        let err = m.setup_experiment(Some(1.5), 0.0).unwrap_err().to_string();
        assert_eq!(err, "integrator tolerance 1.5 must be a number in (0, 1)");
        assert_eq!(m.setup.tolerance.experiment, None);
        assert!(m.set_real(RealVariable::F.value_reference(), 1.0).is_err());
        assert!(m.do_step(0.0, 0.01, &Logger::silent()).is_err());
    }
}
