fn main() {
    if let Err(e) = quadload_model_description::codegen::generate_for_build(
        "QuadLoadPlant.xml",
        "model_description.rs",
    ) {
        panic!("cannot generate the plant's model description tables: {e}");
    }
}
