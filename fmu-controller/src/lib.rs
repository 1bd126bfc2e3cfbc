//! # quadload-fmu-controller
//!
//! The FMI model behind `LqrTracker.fmu`, `MpcTracker.fmu` (the quadrotor with a load),
//! `QuadrotorLqr.fmu` and `QuadrotorMpc.fmu` (the plain quadrotor): parameters, the measured
//! state, sampling and holding of commands, and the reference table, mapped onto
//! `quadload-control`; written once over the vehicle (`TrackerModel<Law, NX, NU>`, the law
//! naming its vehicle). The four cdylib crates in `lqr/`, `mpc/`, `quadrotor-lqr/` and
//! `quadrotor-mpc/` export it with `quadload_fmi_export::export_fmi2_cs!`.
//!
//! - [`lqr_description`], [`mpc_description`], [`quadrotor_lqr_description`],
//!   [`quadrotor_mpc_description`]: the tables generated from each FMU's own XML
//!   (value references, variable enums, the variable table `MODEL`, typed start values
//!   `START`); other crates (the CLI's SSP writer) read them here;
//! - `law`: the [`Law`] trait and the roles; `load_laws` ([`Lqr`], [`MpcLaw`]) and
//!   `quadrotor_laws` ([`QuadrotorLqr`], [`QuadrotorMpcLaw`]), each mapping its own
//!   description's variables onto the tracker's roles;
//! - `vehicle`: [`TrackerVehicle`], a vehicle's model parameters as FMU variables;
//! - `tracker`: [`TrackerModel`], the FMI model over a law: what the host configures, the
//!   samples, initialization (the schedule built from the configuration) and steps;
//! - `fmu_state`: the tracker's FMU state, its fields listed once; restoring keeps the
//!   instance's schedule when the state's configuration is the one it was built from;
//! - [`noise`]: the measurement noise a tracker adds to what it measures (a pure function of
//!   seed, sample and state).

pub mod lqr_description {
    include!(concat!(env!("OUT_DIR"), "/lqr_description.rs"));
}
pub mod mpc_description {
    include!(concat!(env!("OUT_DIR"), "/mpc_description.rs"));
}
pub mod quadrotor_lqr_description {
    include!(concat!(env!("OUT_DIR"), "/quadrotor_lqr_description.rs"));
}
pub mod quadrotor_mpc_description {
    include!(concat!(env!("OUT_DIR"), "/quadrotor_mpc_description.rs"));
}

#[macro_use]
mod law;
mod fmu_state;
mod load_laws;
pub mod noise;
mod quadrotor_laws;
mod tracker;
mod vehicle;

pub use law::{BooleanRole, IntegerRole, Law, QpSolver, RealRole, StringRole, TrackerStart};
pub use load_laws::{Lqr, MpcLaw};
pub use quadrotor_laws::{QuadrotorLqr, QuadrotorMpcLaw};
pub use tracker::TrackerModel;
pub use vehicle::{ModelParameter, TrackerVehicle};

/// `LqrTracker.fmu`'s model: the LQR over the quadrotor with a load.
pub type LqrTrackerModel = TrackerModel<Lqr, 8, 2>;
/// `MpcTracker.fmu`'s model.
pub type MpcTrackerModel = TrackerModel<MpcLaw, 8, 2>;
/// `QuadrotorLqr.fmu`'s model: the same tracker over the plain quadrotor.
pub type QuadrotorLqrModel = TrackerModel<QuadrotorLqr, 6, 2>;
/// `QuadrotorMpc.fmu`'s model.
pub type QuadrotorMpcModel = TrackerModel<QuadrotorMpcLaw, 6, 2>;

#[cfg(test)]
mod tests {
    use quadload_model_description::{ModelInfo, ValueType};

    use crate::{Law, Lqr, MpcLaw, QuadrotorLqr, QuadrotorMpcLaw};

    /// Every variable of a law's own description has a role, and nothing else does.
    fn every_variable_has_a_role<L: Law<NX, NU>, const NX: usize, const NU: usize>() {
        let info: &ModelInfo = L::info();
        for v in info.variables.iter() {
            let vr = v.value_reference;
            let known = match v.value_type {
                ValueType::Real => L::real_role(vr).is_ok(),
                ValueType::Integer => L::integer_role(vr).is_ok(),
                ValueType::Boolean => L::boolean_role(vr).is_ok(),
                ValueType::String => L::string_role(vr).is_ok(),
            };
            assert!(known, "{}: {} has no role", info.model_identifier, v.name);
        }
        let unused = 9999;
        assert!(L::real_role(unused).is_err());
        assert!(L::integer_role(unused).is_err());
    }

    #[test]
    fn each_law_covers_its_own_description() {
        every_variable_has_a_role::<Lqr, 8, 2>();
        every_variable_has_a_role::<MpcLaw, 8, 2>();
        every_variable_has_a_role::<QuadrotorLqr, 6, 2>();
        every_variable_has_a_role::<QuadrotorMpcLaw, 6, 2>();
        // The MPC's own outputs are not the LQR's.
        let qp_time = crate::mpc_description::RealVariable::QP_SOLVE_TIME.value_reference();
        assert!(<Lqr as Law<8, 2>>::real_role(qp_time).is_err());
        assert!(<MpcLaw as Law<8, 2>>::real_role(qp_time).is_ok());
    }
}
