//! The model of `QuadrotorPlant.fmu`: the plain planar quadrotor of
//! `quadload_physics::quadrotor` (the paper's first vehicle, without a load) as a
//! [`quadload_fmi_export::Model`]. The thin cdylib in `cdylib/` (`libquadload_quadrotor.so`)
//! exports it with `export_fmi2_cs!`.
//!
//! What must hold: the interface is `modelDescription/QuadrotorPlant.xml` alone (the build
//! script generates [`model_description`] from it); the physics is the physics core's alone
//! ([`QuadrotorModel`] only maps FMI variables onto it and integrates it). This library
//! exports no C symbols, so that other crates (the CLI's packaging) can link its tables
//! beside another FMU's library without the 34 `fmi2*` functions being defined twice.

pub mod model_description {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}

mod quadrotor;

pub use quadrotor::QuadrotorModel;

#[cfg(test)]
mod tests {
    use quadload_model_description::{Causality, Initial, Start, ValueType};
    use quadload_physics::quadrotor::QuadrotorParams;
    use quadload_physics::Vehicle;

    use crate::model_description::{RealVariable, MODEL, START};

    #[test]
    fn every_variable_of_the_description_is_one_enum_variant() {
        for v in MODEL.variables.iter() {
            assert_eq!(v.value_type, ValueType::Real, "{}", v.name);
            let name = RealVariable::try_from(v.value_reference).map(|x| x.name());
            assert_eq!(name, Ok(&*v.name));
        }
        assert_eq!(RealVariable::ALL.len(), MODEL.variables.len());
        let unknown = RealVariable::try_from(8).unwrap_err();
        assert_eq!(
            unknown.to_string(),
            "no Real variable with value reference 8"
        );
    }

    #[test]
    fn the_description_names_the_physics_cores_states_inputs_and_defaults() {
        // The state outputs, in order, are the vehicle's states (initial="exact": their start
        // values are the initial state), the inputs its inputs.
        let exact_outputs: Vec<&str> = MODEL
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.initial == Initial::Exact)
            .map(|v| &*v.name)
            .collect();
        assert_eq!(exact_outputs, QuadrotorParams::STATE_NAMES);
        let inputs: Vec<&str> = MODEL
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| &*v.name)
            .collect();
        assert_eq!(inputs, QuadrotorParams::INPUT_NAMES);
        // The start values are the physics core's defaults, hovering.
        let defaults = QuadrotorParams::default();
        let start = crate::QuadrotorModel::with_start_values();
        assert_eq!(*start.params(), defaults);
        assert_eq!(
            [START.F1, START.F2],
            <[f64; 2]>::from(defaults.hover_input())
        );
        assert_eq!(start.state(), defaults.hover_state(0.0, 0.0));
        assert_eq!(RealVariable::M_Q.variable().start, Start::Real(START.m_Q));
        assert_eq!(MODEL.default_tolerance, Some(START.rtol));
    }
}
