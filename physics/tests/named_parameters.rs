//! Each vehicle's parameters by name reach exactly its own fields: every listed parameter
//! once, each write changing the field that validation names, and nothing else.

use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::{NamedParameters, Parameter};
use quadload_physics::{Params, Vehicle};

fn each_listed_parameter_is_its_own_field<V, const NX: usize, const NU: usize>(defaults: V)
where
    V: Vehicle<NX, NU> + NamedParameters + PartialEq + std::fmt::Debug,
{
    for (k, &p) in V::PARAMETERS.iter().enumerate() {
        assert!(!V::PARAMETERS[..k].contains(&p), "{p:?} listed twice");
        let mut v = defaults.clone();
        let field = v.parameter_mut(p).expect("a listed parameter is reachable");
        assert!(field.is_finite(), "{p:?}");
        // A negative value is invalid for every parameter (g >= 0 included): validation
        // names the field written.
        *field = -1.0;
        let err = v.validate().expect_err("a negative parameter is invalid");
        assert_eq!(err.name, p.name());
        assert_eq!(err.value, -1.0);
        // Written back, the vehicle is the default again: no other field moved.
        *v.parameter_mut(p).unwrap() = *defaults.clone().parameter_mut(p).unwrap();
        assert_eq!(v, defaults);
    }
    for p in Parameter::ALL {
        if !V::PARAMETERS.contains(&p) {
            assert!(defaults.clone().parameter_mut(p).is_none(), "{p:?}");
        }
    }
}

#[test]
fn both_vehicles_name_their_parameters() {
    each_listed_parameter_is_its_own_field::<Params, 8, 2>(Params::default());
    each_listed_parameter_is_its_own_field::<QuadrotorParams, 6, 2>(QuadrotorParams::default());
    assert_eq!(Params::PARAMETERS.len(), 6);
    assert_eq!(QuadrotorParams::PARAMETERS.len(), 4);
}
