fn main() {
    for (xml, out) in [
        ("QuadLoadPlant.xml", "load_description.rs"),
        ("QuadrotorPlant.xml", "quadrotor_description.rs"),
    ] {
        if let Err(e) = quadload_model_description::codegen::generate_for_build(xml, out) {
            panic!("cannot generate the plant's model description tables: {e}");
        }
    }
}
