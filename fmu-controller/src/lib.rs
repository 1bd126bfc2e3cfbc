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
