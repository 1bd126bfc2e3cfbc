fn main() {
    for (xml, out) in [
        ("QuadLoadSensor.xml", "load_sensor_description.rs"),
        ("QuadrotorSensor.xml", "quadrotor_sensor_description.rs"),
        ("QuadLoadEstimator.xml", "load_estimator_description.rs"),
        (
            "QuadrotorEstimator.xml",
            "quadrotor_estimator_description.rs",
        ),
    ] {
        if let Err(e) = quadload_model_description::codegen::generate_for_build(xml, out) {
            panic!("cannot generate the model description tables of {xml}: {e}");
        }
    }
}
