//! `QuadrotorEstimator.fmu`: the state estimator of the plain quadrotor.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_estimation::QuadrotorEstimatorModel);
