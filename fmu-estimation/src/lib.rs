//! # quadload-fmu-estimation
//!
//! The FMI models behind `QuadLoadSensor.fmu`, `QuadrotorSensor.fmu` (the sensor suites),
//! `QuadLoadEstimator.fmu` and `QuadrotorEstimator.fmu` (the state estimators), mapped onto
//! `quadload-estimation`: the sensor model written once over a sensor description
//! ([`SensorModel`]), the estimator over an estimator description ([`EstimatorModel`]);
//! the four cdylib crates beside this one (`load-sensor/`, `quadrotor-sensor/`,
//! `load-estimator/`, `quadrotor-estimator/`) export them with
//! `quadload_fmi_export::export_fmi2_cs!`.
//!
//! - [`load_sensor_description`], [`quadrotor_sensor_description`],
//!   [`load_estimator_description`], [`quadrotor_estimator_description`]: the tables
//!   generated from each FMU's own XML in `modelDescription/`;
//! - `roles`: what each variable stands for, and the description traits;
//! - `descriptions`: each description's variables mapped onto the roles (exhaustive
//!   matches: a variable added to an XML and not handled is a compile error);
//! - `clock`: sample instants and the communication steps that keep them;
//! - `sensor_fmu`, `estimator_fmu`: the models; `fields`: their FMU states' fields.

pub mod load_sensor_description {
    include!(concat!(env!("OUT_DIR"), "/load_sensor_description.rs"));
}
pub mod quadrotor_sensor_description {
    include!(concat!(env!("OUT_DIR"), "/quadrotor_sensor_description.rs"));
}
pub mod load_estimator_description {
    include!(concat!(env!("OUT_DIR"), "/load_estimator_description.rs"));
}
pub mod quadrotor_estimator_description {
    include!(concat!(
        env!("OUT_DIR"),
        "/quadrotor_estimator_description.rs"
    ));
}

mod clock;
mod descriptions;
mod estimator_fmu;
mod fields;
mod roles;
mod sensor_fmu;

pub use descriptions::{LoadEstimator, LoadSensor, QuadrotorEstimator, QuadrotorSensor};
pub use estimator_fmu::EstimatorModel;
pub use roles::{EstimatorDescription, ModelledVehicle, SensorDescription};
pub use sensor_fmu::SensorModel;

/// `QuadLoadSensor.fmu`'s model.
pub type QuadLoadSensorModel = SensorModel<LoadSensor>;
/// `QuadrotorSensor.fmu`'s model.
pub type QuadrotorSensorModel = SensorModel<QuadrotorSensor>;
/// `QuadLoadEstimator.fmu`'s model.
pub type QuadLoadEstimatorModel = EstimatorModel<LoadEstimator>;
/// `QuadrotorEstimator.fmu`'s model.
pub type QuadrotorEstimatorModel = EstimatorModel<QuadrotorEstimator>;
