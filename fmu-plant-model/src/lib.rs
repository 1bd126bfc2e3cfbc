//! # quadload-fmu-plant-model
//!
//! The model behind the plant FMUs, written once over the vehicle
//! (`PlantModel<V, NX, NU>` with `V: quadload_physics::Vehicle<NX, NU>`, as
//! `quadload-fmu-controller` serves every tracker): `QuadLoadPlant.fmu` (the quadrotor with a
//! load, [`LoadPlantModel`], Co-Simulation and Model Exchange) and `QuadrotorPlant.fmu` (the
//! plain planar quadrotor, [`QuadrotorPlantModel`]). The crates `fmu-plant/`
//! (`libquadload_plant.so`) and `fmu-quadrotor/` (`libquadload_quadrotor.so`) export them with
//! `quadload_fmi_export::export_fmi2_cs!` (and `export_fmi2_me!`); this library exports no C
//! symbols, so that other crates can link both plants' tables.
//!
//! - [`load_description`], [`quadrotor_description`]: the tables generated from each FMU's own
//!   XML (value references, variable enums, the variable table `MODEL`, typed start values
//!   `START`), re-exported as `quadload_plant::model_description` and
//!   `quadload_fmu_quadrotor::model_description`;
//! - `plant`: [`PlantModel`], the FMI model over a vehicle: variables by role, the parameters
//!   checked at every write, the FMU state's fields listed once and checked when restored;
//! - `vehicle`: [`PlantVehicle`], what a plant needs of its vehicle (the roles of its
//!   description's variables, its inputs and outputs), and [`Flight`], what integrates it;
//! - `smooth`: [`SmoothFlight`], the flight of a vehicle without switching events (the plain
//!   quadrotor): Dormand-Prince 5(4) over `Vehicle::derivative`;
//! - `quadrotor`: the plain quadrotor as a plant;
//! - `load`: the quadrotor with a load as a plant: the hybrid cable in Co-Simulation, the link
//!   coordinates, event indicators and exact directional derivatives of Model Exchange.
//!
//! What must hold: the interfaces are the XML files alone; the physics is the physics core's
//! alone (the models map FMI variables onto it and integrate it); nothing in `plant` names a
//! vehicle's variables, states or parameters; what differs between the plants is a method or
//! an associated type of [`PlantVehicle`] or [`Flight`], never a branch on the vehicle.

pub mod load_description {
    include!(concat!(env!("OUT_DIR"), "/load_description.rs"));
}
pub mod quadrotor_description {
    include!(concat!(env!("OUT_DIR"), "/quadrotor_description.rs"));
}

#[macro_use]
mod vehicle;
pub mod load;
mod plant;
mod quadrotor;
mod smooth;

pub use plant::PlantModel;
pub use quadrotor::QuadrotorOutput;
pub use smooth::{SmoothFlight, SmoothSaved};
pub use vehicle::{Flight, NoRole, PlantVehicle, Point, RealRole, Setup};

/// `QuadLoadPlant.fmu`'s model: the quadrotor with a load.
pub type LoadPlantModel = PlantModel<quadload_physics::Params, 8, 2>;
/// `QuadrotorPlant.fmu`'s model: the plain planar quadrotor.
pub type QuadrotorPlantModel = PlantModel<quadload_physics::quadrotor::QuadrotorParams, 6, 2>;

#[cfg(test)]
mod tests {
    use quadload_model_description::{Causality, Initial, Start, ValueType};
    use quadload_physics::quadrotor::QuadrotorParams;
    use quadload_physics::Vehicle;

    use crate::{load_description as load, quadrotor_description as quadrotor};
    use crate::{PlantVehicle, RealRole};

    /// Every Real variable of a vehicle's description has the role its name and causality
    /// say: the exact outputs are the states in the vehicle's order, the inputs its inputs in
    /// order, each parameter named as its `Parameter`, `rtol` the tolerance; the rest are
    /// outputs (or locals) the vehicle computes.
    fn roles_follow_the_description<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize>() {
        let info = V::info();
        let (mut states, mut inputs) = (Vec::new(), Vec::new());
        for v in info
            .variables
            .iter()
            .filter(|v| v.value_type == ValueType::Real)
        {
            let role = V::real_role(v.value_reference).expect("every Real variable has a role");
            match role {
                RealRole::State(i) => {
                    assert_eq!(V::STATE_NAMES[i], v.name);
                    assert_eq!(
                        (v.causality, v.initial),
                        (Causality::Output, Initial::Exact)
                    );
                    states.push(&*v.name);
                }
                RealRole::Input(i) => {
                    assert_eq!(V::INPUTS[i], v.name);
                    assert_eq!(v.causality, Causality::Input);
                    inputs.push(&*v.name);
                }
                RealRole::Parameter(p) => {
                    assert_eq!(p.name(), v.name);
                    assert!(V::PARAMETERS.contains(&p), "{}", v.name);
                }
                RealRole::Tolerance => assert_eq!(v.name, "rtol"),
                RealRole::Output(_) => assert!(
                    matches!(v.causality, Causality::Output | Causality::Local),
                    "{}",
                    v.name
                ),
            }
        }
        assert_eq!(states, V::STATE_NAMES);
        assert_eq!(inputs, V::INPUTS);
        assert_eq!(&V::INPUTS[..NU], V::INPUT_NAMES);
        assert!(V::real_role(9999).is_err() && V::integer_role(0).is_err());
    }

    #[test]
    fn both_vehicles_map_their_descriptions_by_role() {
        roles_follow_the_description::<quadload_physics::Params, 8, 2>();
        roles_follow_the_description::<QuadrotorParams, 6, 2>();
    }

    #[test]
    fn every_variable_of_the_load_description_is_one_enum_variant() {
        use load::{BooleanVariable, RealVariable, MODEL};
        for v in MODEL.variables.iter() {
            let name = match v.value_type {
                ValueType::Real => RealVariable::try_from(v.value_reference).map(|x| x.name()),
                ValueType::Boolean => {
                    BooleanVariable::try_from(v.value_reference).map(|x| x.name())
                }
                other => panic!("the plant has no {other:?} variables"),
            };
            assert_eq!(name, Ok(&*v.name));
        }
        assert_eq!(
            RealVariable::ALL.len() + BooleanVariable::ALL.len(),
            MODEL.variables.len()
        );
        let unknown = RealVariable::try_from(14).unwrap_err();
        assert_eq!(
            unknown.to_string(),
            "no Real variable with value reference 14"
        );
    }

    #[test]
    fn typed_start_values_of_the_load_plant_are_the_declared_ones() {
        use load::{BooleanVariable, RealVariable, START};
        assert_eq!(RealVariable::M_Q.variable().start, Start::Real(START.m_Q));
        assert_eq!(START.F1, 2.8449);
        assert_eq!(
            BooleanVariable::RIGID_ROD.variable().start,
            Start::Boolean(START.rigid_rod)
        );
    }

    #[test]
    fn every_variable_of_the_quadrotor_description_is_one_enum_variant() {
        use quadrotor::{RealVariable, MODEL};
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
    fn the_quadrotor_description_names_the_physics_cores_states_inputs_and_defaults() {
        use quadrotor::{RealVariable, MODEL, START};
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
        let start = crate::QuadrotorPlantModel::with_start_values();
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
