//! # quadload-fmu-controller
//!
//! The FMI model behind `LqrTracker.fmu` and `MpcTracker.fmu`: parameters, the measured
//! state, sampling and holding of commands, and the reference table, mapped onto
//! `quadload-control`. The two cdylib crates in `lqr/` and `mpc/` export it with
//! `quadload_fmi_export::export_fmi2_cs!`.
//!
//! - [`lqr_description`], [`mpc_description`]: the tables generated from each FMU's own XML
//!   (value references, variable enums, the variable table `MODEL`, typed start values
//!   `START`); other crates (the CLI's SSP writer) read them here;
//! - `law`: the two laws ([`Lqr`], [`MpcLaw`]), each mapping its own description's variables
//!   onto the tracker's roles;
//! - `tracker`: [`TrackerModel`], the FMI model over a law.

pub mod lqr_description {
    include!(concat!(env!("OUT_DIR"), "/lqr_description.rs"));
}
pub mod mpc_description {
    include!(concat!(env!("OUT_DIR"), "/mpc_description.rs"));
}

mod law;
mod tracker;

pub use law::{
    BooleanRole, IntegerRole, Law, Lqr, ModelParameter, MpcLaw, QpSolver, RealRole, StringRole,
    TrackerStart,
};
pub use tracker::TrackerModel;

#[cfg(test)]
mod tests {
    use quadload_model_description::{ModelInfo, ValueType};

    use crate::{Law, Lqr, MpcLaw};

    /// Every variable of a law's own description has a role, and nothing else does.
    fn every_variable_has_a_role<L: Law>() {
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
        every_variable_has_a_role::<Lqr>();
        every_variable_has_a_role::<MpcLaw>();
        // The MPC's own outputs are not the LQR's.
        let qp_time = crate::mpc_description::RealVariable::QP_SOLVE_TIME.value_reference();
        assert!(Lqr::real_role(qp_time).is_err());
        assert!(MpcLaw::real_role(qp_time).is_ok());
    }
}
