//! `QuadLoadPlant.fmu`: the nonlinear plant of `quadload-physics` behind the FMI 2.0
//! Co-Simulation and Model Exchange APIs of `quadload-fmi-export`.

pub mod model_description {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}

mod exchange;
mod plant;

pub use plant::PlantModel;

quadload_fmi_export::export_fmi2_cs!(crate::PlantModel);
quadload_fmi_export::export_fmi2_me!(crate::PlantModel);

#[cfg(test)]
mod tests {
    use quadload_model_description::{Start, ValueType};

    use crate::model_description::{BooleanVariable, RealVariable, MODEL, START};

    #[test]
    fn every_variable_of_the_description_is_one_enum_variant() {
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
    fn typed_start_values_are_the_declared_ones() {
        assert_eq!(RealVariable::M_Q.variable().start, Start::Real(START.m_Q));
        assert_eq!(START.F1, 2.8449);
        assert_eq!(
            BooleanVariable::RIGID_ROD.variable().start,
            Start::Boolean(START.rigid_rod)
        );
    }
}
