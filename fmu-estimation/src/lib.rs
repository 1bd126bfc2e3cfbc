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

#[cfg(test)]
mod tests {
    use quadload_estimation::{FilterSettings, SensorSettings};
    use quadload_model_description::{ModelInfo, ValueType};

    use crate::{
        EstimatorDescription, LoadEstimator, LoadSensor, QuadrotorEstimator, QuadrotorSensor,
        SensorDescription,
    };

    fn every_variable_has_a_role(
        info: &ModelInfo,
        real: impl Fn(u32) -> bool,
        integer: impl Fn(u32) -> bool,
        boolean: impl Fn(u32) -> bool,
    ) {
        for v in info.variables.iter() {
            let vr = v.value_reference;
            let known = match v.value_type {
                ValueType::Real => real(vr),
                ValueType::Integer => integer(vr),
                ValueType::Boolean => boolean(vr),
                ValueType::String => false,
            };
            assert!(known, "{}: {} has no role", info.model_identifier, v.name);
        }
        assert!(!real(9999) && !integer(9999) && !boolean(9999));
    }

    fn sensor<D: SensorDescription>() {
        every_variable_has_a_role(
            D::info(),
            |vr| D::real(vr).is_ok(),
            |vr| D::integer(vr).is_ok(),
            |vr| D::boolean(vr).is_ok(),
        );
        // The start values are the library's perfect sensor.
        assert_eq!(D::start(), SensorSettings::default());
        assert_eq!(
            D::channels().len(),
            D::info()
                .variables
                .iter()
                .filter(|v| v.name.ends_with("_meas"))
                .count()
        );
    }

    fn estimator<D: EstimatorDescription>(mass_error_sigma: f64) {
        every_variable_has_a_role(
            D::info(),
            |vr| D::real(vr).is_ok(),
            |vr| D::integer(vr).is_ok(),
            |vr| D::boolean(vr).is_ok(),
        );
        // The start values are the library's defaults (the plain quadrotor's mass error prior
        // scaled to its own mass) and valid.
        let (settings, _) = D::start();
        assert_eq!(
            settings,
            FilterSettings {
                mass_error_sigma,
                ..FilterSettings::default()
            }
        );
        assert!(settings.validate().is_ok());
    }

    #[test]
    fn each_description_covers_its_variables_and_starts_at_the_library_defaults() {
        sensor::<LoadSensor>();
        sensor::<QuadrotorSensor>();
        estimator::<LoadEstimator>(0.01);
        estimator::<QuadrotorEstimator>(0.05);
        assert!(FilterSettings::default().validate().is_ok());
    }
}
