fn main() {
    if let Err(e) = quadload_model_description::codegen::generate_for_build(
        "QuadrotorPlant.xml",
        "model_description.rs",
    ) {
        panic!("cannot generate the quadrotor's model description tables: {e}");
    }
}
