//! `LqrTracker.fmu`: the shared tracker model with the LQR law.
quadload_fmi_export::export_fmi2_cs!(
    quadload_fmu_controller::TrackerModel<quadload_fmu_controller::Lqr>
);
