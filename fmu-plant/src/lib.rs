//! `QuadLoadPlant.fmu`: the nonlinear plant of `quadload-physics` behind the FMI 2.0
//! Co-Simulation API of `quadload-fmi-export`.

pub mod model_description {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}

mod plant;

pub use plant::PlantModel;

quadload_fmi_export::export_fmi2_cs!(crate::PlantModel);
