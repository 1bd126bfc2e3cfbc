//! `QuadLoadPlant.fmu`'s vehicle: the planar quadrotor with a load on a cable (hybrid
//! taut/slack, with located switching times and the re-tautening jerk) or a rigid rod, of
//! `quadload_physics` ([`Params`], 8 states), in both interfaces.
//!
//! - this module: the roles of `QuadLoadPlant.xml`'s variables, the six inputs (the thrusts
//!   `F1, F2`, then the external forces `F_Ly, F_Lz, F_Qy, F_Qz`), the outputs (the
//!   quadrotor's position and velocity, the tension, `cable_slack`, the link coordinates `r`,
//!   `dr` and the derivatives), all of the current point of [`LoadFlight`];
//! - `flight`: [`LoadFlight`], the Co-Simulation hybrid plant or the Model Exchange flight in
//!   link coordinates, and what an FMU state keeps of them;
//! - `values`: the Real variables over the link coordinates and their exact directional
//!   derivatives (one function over dual numbers);
//! - `exchange`: the Model Exchange calls.
//!
//! The forces enter through `physics::taut::forced_derivative_generic` (taut) and each body's
//! own acceleration (slack); zero forces give the undisturbed plant to the bit.

mod exchange;
mod flight;
mod values;

use nalgebra::SVector;
use quadload_fmi_export::{ModelError, StateError, StateFields, Tolerance};
use quadload_model_description::{ModelInfo, UnknownValueReference, ValueType};
use quadload_physics::hybrid::Mode;
use quadload_physics::link_coordinates::{self as link, LinkState};
use quadload_physics::slack::{self, fidx, FreeState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{Forces, Input, Link, Params};

pub use flight::{LinkFlight, LoadFlight, Running};
pub use values::JacobianCache;

use crate::load_description::{BooleanVariable, RealVariable, MODEL, START};
use crate::plant::not_settable;
use crate::vehicle::{PlantVehicle, Point, RealRole, Setup};

/// The load vehicle's Real outputs beyond its state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadOutput {
    /// Entry `i` of the quadrotor's free state `y_Q, z_Q, dy_Q, dz_Q` (`slack::fidx`).
    Quadrotor(usize),
    /// The cable's tension `T` (0 while slack).
    Tension,
    /// A link coordinate (`r`, `dr`) or a derivative (`der(...)`), of `values`.
    Link(RealVariable),
}

type LoadPoint<'a> = Point<'a, Params, 8, 2>;

/// The thrusts and the external forces of the plant's six inputs.
pub(crate) fn split(inputs: &[f64; 6]) -> (Input, Forces) {
    (
        Input::new(inputs[0], inputs[1]),
        Forces::new(inputs[2], inputs[3], inputs[4], inputs[5]),
    )
}

/// The current point in link coordinates: mode, states, inputs (thrusts and forces).
/// Before initialization the initial state, taut.
pub(crate) fn link_point(at: &LoadPoint<'_>) -> (Mode, LinkState, Input, Forces) {
    let p = &at.setup.params;
    let (mode, w) = match at.flight {
        Some(LoadFlight::ModelExchange(f)) => (f.mode, f.w),
        Some(LoadFlight::CoSimulation(plant)) if plant.is_slack() => {
            (Mode::Slack, link::from_free(&plant.free_state()))
        }
        Some(LoadFlight::CoSimulation(plant)) => (Mode::Taut, link::from_taut(p, &plant.state())),
        None => (Mode::Taut, link::from_taut(p, at.initial_state)),
    };
    let (u, f) = split(at.inputs);
    (mode, w, u, f)
}

fn free_state(at: &LoadPoint<'_>) -> FreeState {
    match at.flight {
        Some(LoadFlight::ModelExchange(f)) => link::to_free(&f.w),
        Some(LoadFlight::CoSimulation(plant)) => plant.free_state(),
        None => slack::from_taut(&at.setup.params, at.initial_state),
    }
}

fn tension(at: &LoadPoint<'_>) -> f64 {
    let p = &at.setup.params;
    let (u, f) = split(at.inputs);
    match at.flight {
        Some(LoadFlight::ModelExchange(flight)) if flight.mode == Mode::Slack => 0.0,
        Some(LoadFlight::ModelExchange(flight)) => {
            taut::forced_tension(p, &link::taut_part(&flight.w), &u, &f)
        }
        Some(LoadFlight::CoSimulation(plant)) => plant.tension(&u),
        None => taut::forced_tension(p, at.initial_state, &u, &f),
    }
}

fn is_slack(at: &LoadPoint<'_>) -> bool {
    at.flight.is_some_and(LoadFlight::is_slack)
}

fn rigid_rod(p: &Params) -> bool {
    p.link == Link::RigidRod
}

impl PlantVehicle<8, 2> for Params {
    const NOUN: &'static str = "plant";
    const INPUTS: &'static [&'static str] = &["F1", "F2", "F_Ly", "F_Lz", "F_Qy", "F_Qz"];
    type Inputs = [f64; 6];
    type Output = LoadOutput;
    type Flight = LoadFlight;
    /// The Jacobian at the last point a directional derivative was asked for.
    type Cache = JacobianCache;

    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn start() -> (Setup<Self>, SVector<f64, 8>, [f64; 6]) {
        let s = START;
        let params = Params {
            m_q: s.m_Q,
            m_l: s.m_L,
            l: s.l,
            j_q: s.J_Q,
            l_q: s.l_Q,
            g: s.g,
            link: if s.rigid_rod {
                Link::RigidRod
            } else {
                Link::Cable
            },
        };
        let setup = Setup {
            params,
            tolerance: Tolerance::new(s.rtol),
            start_time: 0.0,
        };
        let state = SVector::from([
            s.y_L, s.z_L, s.phi_L, s.phi_Q, s.dy_L, s.dz_L, s.dphi_L, s.dphi_Q,
        ]);
        (setup, state, [s.F1, s.F2, s.F_Ly, s.F_Lz, s.F_Qy, s.F_Qz])
    }

    fn real_role(vr: u32) -> Result<RealRole<LoadOutput>, UnknownValueReference> {
        use RealVariable as V;
        let output = RealRole::Output;
        Ok(plant_real_roles!(V::try_from(vr)?, V {
            V::Y_L => RealRole::State(idx::Y_L),
            V::Z_L => RealRole::State(idx::Z_L),
            V::PHI_L => RealRole::State(idx::PHI_L),
            V::PHI_Q => RealRole::State(idx::PHI_Q),
            V::DY_L => RealRole::State(idx::DY_L),
            V::DZ_L => RealRole::State(idx::DZ_L),
            V::DPHI_L => RealRole::State(idx::DPHI_L),
            V::DPHI_Q => RealRole::State(idx::DPHI_Q),
            V::Y_Q => output(LoadOutput::Quadrotor(fidx::Y_Q)),
            V::Z_Q => output(LoadOutput::Quadrotor(fidx::Z_Q)),
            V::DY_Q => output(LoadOutput::Quadrotor(fidx::DY_Q)),
            V::DZ_Q => output(LoadOutput::Quadrotor(fidx::DZ_Q)),
            V::T => output(LoadOutput::Tension),
            v @ (V::R
            | V::DR
            | V::DER_Y_L_
            | V::DER_Z_L_
            | V::DER_PHI_L_
            | V::DER_PHI_Q_
            | V::DER_DY_L_
            | V::DER_DZ_L_
            | V::DER_DPHI_L_
            | V::DER_DPHI_Q_
            | V::DER_R_
            | V::DER_DR_) => output(LoadOutput::Link(v)),
            V::F_LY => RealRole::Input(2),
            V::F_LZ => RealRole::Input(3),
            V::F_QY => RealRole::Input(4),
            V::F_QZ => RealRole::Input(5),
            V::M_L => RealRole::Parameter(Parameter::ML),
            V::L => RealRole::Parameter(Parameter::L),
        }))
    }

    no_integer_or_string_roles!(crate::load_description);

    /// The experiment's start time (the hybrid plant's clock starts there) and `rigid_rod`.
    fn setup_extra_fields<F: StateFields>(
        setup: &mut Setup<Self>,
        fields: &mut F,
    ) -> Result<(), StateError> {
        fields.f64(&mut setup.start_time)?;
        let mut rod = rigid_rod(&setup.params);
        fields.bool(&mut rod)?;
        setup.params.link = if rod { Link::RigidRod } else { Link::Cable };
        Ok(())
    }

    fn output(which: LoadOutput, at: &LoadPoint<'_>) -> f64 {
        match which {
            LoadOutput::Quadrotor(i) => free_state(at)[i],
            LoadOutput::Tension => tension(at),
            LoadOutput::Link(v) => {
                let (mode, w, u, f) = link_point(at);
                let p = &at.setup.params;
                values::real_generic::<f64>(p, v, mode, &w.into(), &u.into(), &f.into())
                    .unwrap_or(f64::NAN)
            }
        }
    }

    fn get_boolean(vr: u32, at: &LoadPoint<'_>) -> Result<bool, ModelError> {
        Ok(match BooleanVariable::try_from(vr)? {
            BooleanVariable::CABLE_SLACK => is_slack(at),
            BooleanVariable::RIGID_ROD => rigid_rod(&at.setup.params),
        })
    }

    fn set_boolean(vr: u32, value: bool, setup: &mut Setup<Self>) -> Result<(), ModelError> {
        match BooleanVariable::try_from(vr)? {
            BooleanVariable::RIGID_ROD => {
                setup.params.link = if value { Link::RigidRod } else { Link::Cable };
                Ok(())
            }
            BooleanVariable::CABLE_SLACK => Err(not_settable(ValueType::Boolean, vr)),
        }
    }

    fn directional_derivative(
        at: &LoadPoint<'_>,
        cache: &mut JacobianCache,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), ModelError> {
        let (mode, w, u, f) = link_point(at);
        values::directional_derivative(
            &at.setup.params,
            (mode, &w, &u, &f),
            cache,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
    }
}
