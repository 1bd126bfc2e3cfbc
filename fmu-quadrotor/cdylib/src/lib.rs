//! `QuadrotorPlant.fmu`'s shared library: the quadrotor model of `quadload-fmu-quadrotor`
//! behind the 34 FMI 2.0 Co-Simulation functions of `quadload-fmi-export`.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_quadrotor::QuadrotorModel);
// The same model behind the FMI 3.0 functions (the FMI 3.0 archive ships this library too).
quadload_fmi_export::export_fmi3!(quadload_fmu_quadrotor::QuadrotorModel);
