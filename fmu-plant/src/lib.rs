//! `QuadLoadPlant.fmu`'s shared library (`libquadload_plant.so`): the load vehicle's model of
//! `quadload-fmu-plant-model` behind the FMI 2.0 Co-Simulation and Model Exchange functions
//! of `quadload-fmi-export`. Other crates read the model description's tables here
//! ([`model_description`]).

pub use quadload_fmu_plant_model::load_description as model_description;

/// `QuadLoadPlant.fmu`'s model.
pub type PlantModel = quadload_fmu_plant_model::LoadPlantModel;

quadload_fmi_export::export_fmi2_cs!(crate::PlantModel);
quadload_fmi_export::export_fmi2_me!(crate::PlantModel);
