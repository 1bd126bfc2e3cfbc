//! `QuadrotorSensor.fmu`: the sensor suite of the plain quadrotor.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_estimation::QuadrotorSensorModel);
