//! The model of `QuadrotorPlant.fmu`, the plain planar quadrotor (the paper's first vehicle,
//! without a load): `quadload-fmu-plant-model`'s plant over
//! `quadload_physics::quadrotor::QuadrotorParams`, and its description's tables
//! ([`model_description`]). The thin cdylib in `cdylib/` (`libquadload_quadrotor.so`) exports
//! it with `export_fmi2_cs!`; this library exports no C symbols, so that other crates (the
//! CLI's packaging) can link its tables beside another FMU's library.

pub use quadload_fmu_plant_model::quadrotor_description as model_description;

/// `QuadrotorPlant.fmu`'s model.
pub type QuadrotorModel = quadload_fmu_plant_model::QuadrotorPlantModel;
