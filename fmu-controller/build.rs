fn main() {
    for (xml, out) in [
        ("LqrTracker.xml", "lqr_description.rs"),
        ("MpcTracker.xml", "mpc_description.rs"),
        ("QuadrotorLqr.xml", "quadrotor_lqr_description.rs"),
        ("QuadrotorMpc.xml", "quadrotor_mpc_description.rs"),
    ] {
        if let Err(e) = quadload_model_description::codegen::generate_for_build(xml, out) {
            panic!("cannot generate the controller's model description tables: {e}");
        }
    }
}
