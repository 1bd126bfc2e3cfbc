//! `LqrTracker.fmu`: the shared tracker model with the LQR law.
quadload_fmi_export::export_fmi2_cs!(
    quadload_fmu_controller::TrackerModel<quadload_fmu_controller::Lqr>
);
// The same model behind the FMI 3.0 functions (the FMI 3.0 archive ships this library too).
quadload_fmi_export::export_fmi3!(
    quadload_fmu_controller::TrackerModel<quadload_fmu_controller::Lqr>
);
