//! `QuadrotorLqr.fmu`: the shared tracker model with the LQR law over the plain quadrotor.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_controller::QuadrotorLqrModel);
