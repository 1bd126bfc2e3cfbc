//! `QuadLoadPlant.fmu`'s shared library (`libquadload_plant.so`): the load vehicle's model of
//! `quadload-fmu-plant-model` behind the FMI 2.0 and FMI 3.0 Co-Simulation and Model Exchange
//! functions of `quadload-fmi-export`. Other crates read the model description's tables here
//! ([`model_description`]).

pub use quadload_fmu_plant_model::load_description as model_description;

/// `QuadLoadPlant.fmu`'s model.
pub type PlantModel = quadload_fmu_plant_model::LoadPlantModel;

quadload_fmi_export::export_fmi2_cs!(crate::PlantModel);
quadload_fmi_export::export_fmi2_me!(crate::PlantModel);
// The same model behind the FMI 3.0 functions, Co-Simulation and Model Exchange (the FMI 3.0
// archive ships this library too).
quadload_fmi_export::export_fmi3!(crate::PlantModel, model_exchange);
