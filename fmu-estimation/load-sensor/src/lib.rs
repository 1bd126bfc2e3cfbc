//! `QuadLoadSensor.fmu`: the sensor suite of the quadrotor with a load.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_estimation::QuadLoadSensorModel);
// The same model behind the FMI 3.0 functions (the FMI 3.0 archive ships this library too).
quadload_fmi_export::export_fmi3!(quadload_fmu_estimation::QuadLoadSensorModel);
