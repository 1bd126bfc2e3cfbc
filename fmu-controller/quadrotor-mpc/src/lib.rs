//! `QuadrotorMpc.fmu`: the shared tracker model with the MPC law over the plain quadrotor.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_controller::QuadrotorMpcModel);
