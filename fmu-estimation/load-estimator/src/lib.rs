//! `QuadLoadEstimator.fmu`: the state estimator of the quadrotor with a load.
quadload_fmi_export::export_fmi2_cs!(quadload_fmu_estimation::QuadLoadEstimatorModel);
