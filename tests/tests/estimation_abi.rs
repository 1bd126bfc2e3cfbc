//! The sensor and estimator FMUs through their real shared libraries: a chain plant ->
//! sensor -> estimator flown through the C ABI equals the `quadload-estimation` library fed
//! the same values, bit for bit (for both vehicles, with noise, bias, latency and
//! dropouts); resets and FMU states (in memory and serialized) reproduce the outputs; a
//! step of several periods takes its samples, a step across a sample instant is refused;
//! bad parameters are refused at initialization naming the parameter; edited, foreign and
//! hostile states are refused with a message.

use quadload_estimation::channels::PerKind;
use quadload_estimation::model::{LOAD_CHANNELS, QUADROTOR_CHANNELS};
use quadload_estimation::{Channel, Estimator, FilterSettings, Reading, Sensor, SensorSettings};
use quadload_model_description::ModelInfo;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::Params;
use quadload_tests::raw::{self, Instance, RawFmu, ERROR, OK};
use quadload_tests::{flip_thrusts, reseal_state};

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

fn vrs(m: &ModelInfo, names: impl IntoIterator<Item = String>) -> Vec<u32> {
    names.into_iter().map(|n| vr(m, &n)).collect()
}

/// The sensor settings every test of the chain uses: noise level 1, small biases, latency
/// 2, a tenth of the samples lost.
fn sensor_settings(seed: i32) -> SensorSettings {
    SensorSettings {
        bias: PerKind([0.002, 0.001, 0.005, 0.005]),
        latency: 2,
        dropout_rate: 0.1,
        seed,
        ..SensorSettings::noise_level(1.0)
    }
}

/// Sets the sensor's model parameters by name on an instance in initialization mode.
fn set_sensor_parameters(i: &Instance, m: &ModelInfo, s: &SensorSettings, sensor_only: bool) {
    let words = ["position", "angle", "velocity", "rate"];
    for (k, word) in words.iter().enumerate() {
        assert_eq!(
            i.set_real(&[vr(m, &format!("sigma_{word}"))], &[s.sigma.0[k]]),
            OK
        );
        assert_eq!(
            i.set_real(&[vr(m, &format!("bias_{word}"))], &[s.bias.0[k]]),
            OK
        );
        assert_eq!(
            i.set_boolean(&[vr(m, &format!("measure_{word}"))], &[s.measured.0[k]]),
            OK
        );
    }
    assert_eq!(
        i.set_real(&[vr(m, "sample_period")], &[s.sample_period]),
        OK
    );
    assert_eq!(i.set_integer(&[vr(m, "latency")], &[s.latency as i32]), OK);
    if sensor_only {
        assert_eq!(i.set_real(&[vr(m, "dropout_rate")], &[s.dropout_rate]), OK);
        assert_eq!(i.set_integer(&[vr(m, "noise_seed")], &[s.seed]), OK);
    }
}

struct Chain<'a> {
    sensor: Instance<'a>,
    estimator: Instance<'a>,
    sm: ModelInfo,
    em: ModelInfo,
}

/// What the chain's outputs were at one step: the readings and flag, the estimate's outputs.
#[derive(Debug, PartialEq)]
struct Outputs {
    readings: Vec<f64>,
    valid: bool,
    estimate: Vec<f64>,
    nis_channels: i32,
}

impl Chain<'_> {
    /// One communication step at `t` of `h`: the true values into the sensor, its outputs
    /// and the thrusts of the last period into the estimator, every output read, both
    /// stepped.
    fn step(
        &self,
        channels: &[Channel],
        truth: &[f64],
        thrusts: [f64; 2],
        t: f64,
        h: f64,
    ) -> Outputs {
        let names =
            |suffix: &'static str| channels.iter().map(move |c| format!("{}{suffix}", c.name));
        assert_eq!(self.sensor.set_real(&vrs(&self.sm, names("")), truth), OK);
        let readings = self
            .sensor
            .get_real(&vrs(&self.sm, names("_meas")))
            .unwrap();
        let valid = self.sensor.get_boolean(&[vr(&self.sm, "valid")]).unwrap()[0];
        assert_eq!(
            self.estimator
                .set_real(&vrs(&self.em, names("_meas")), &readings),
            OK
        );
        assert_eq!(
            self.estimator
                .set_boolean(&[vr(&self.em, "valid")], &[valid]),
            OK
        );
        assert_eq!(
            self.estimator
                .set_real(&vrs(&self.em, ["F1".into(), "F2".into()]), &thrusts),
            OK
        );
        let outputs: Vec<u32> = self
            .em
            .variables
            .iter()
            .filter(|v| {
                v.causality == quadload_model_description::Causality::Output
                    && v.value_type == quadload_model_description::ValueType::Real
            })
            .map(|v| v.value_reference)
            .collect();
        let estimate = self.estimator.get_real(&outputs).unwrap();
        let nis_channels = self
            .estimator
            .get_integers(&[vr(&self.em, "nis_channels")])
            .unwrap()[0];
        assert_eq!(self.sensor.do_step(t, h), OK, "{:?}", raw::log_of("sensor"));
        assert_eq!(self.estimator.do_step(t, h), OK);
        Outputs {
            readings,
            valid,
            estimate,
            nis_channels,
        }
    }
}

fn chain<'a>(
    sensor: &'a RawFmu,
    estimator: &'a RawFmu,
    name: &str,
    s: &SensorSettings,
) -> Chain<'a> {
    let (sm, em) = (sensor.description(), estimator.description());
    let si = sensor.instantiate(&format!("{name}-sensor"));
    let ei = estimator.instantiate(&format!("{name}-estimator"));
    for (i, m, only) in [(&si, &sm, true), (&ei, &em, false)] {
        assert_eq!(i.setup(None, 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
        set_sensor_parameters(i, m, s, only);
        assert_eq!(
            i.exit_init(),
            OK,
            "{name}: {:?}",
            raw::log_of(&format!("{name}-estimator"))
        );
    }
    Chain {
        sensor: si,
        estimator: ei,
        sm,
        em,
    }
}

/// The plant's channel values through the C ABI.
fn truth_of(plant: &Instance, pm: &ModelInfo, channels: &[Channel]) -> Vec<f64> {
    plant
        .get_real(&vrs(pm, channels.iter().map(|c| c.name.to_string())))
        .unwrap()
}

#[test]
fn the_chain_through_the_c_abi_is_the_library_to_the_bit() {
    for (plant_name, sensor_name, estimator_name, channels) in [
        (
            "QuadLoadPlant",
            "QuadLoadSensor",
            "QuadLoadEstimator",
            &LOAD_CHANNELS[..],
        ),
        (
            "QuadrotorPlant",
            "QuadrotorSensor",
            "QuadrotorEstimator",
            &QUADROTOR_CHANNELS[..],
        ),
    ] {
        let (plant, sensor, estimator) = (
            RawFmu::packaged(plant_name),
            RawFmu::packaged(sensor_name),
            RawFmu::packaged(estimator_name),
        );
        let pm = plant.description();
        let p = plant.instantiate(&format!("{plant_name}-chain"));
        assert_eq!(p.setup(Some(1e-9), 0.0, None), OK);
        assert_eq!(p.enter_init(), OK);
        assert_eq!(p.exit_init(), OK);
        let settings = sensor_settings(7);
        let c = chain(&sensor, &estimator, sensor_name, &settings);
        let mut library_sensor = Sensor::new(
            settings,
            match plant_name {
                "QuadLoadPlant" => &LOAD_CHANNELS,
                _ => &QUADROTOR_CHANNELS,
            },
        );
        let filter = FilterSettings {
            sensor: SensorSettings {
                dropout_rate: 0.0,
                seed: 0,
                ..settings
            },
            ..FilterSettings::default()
        };
        let mut load_estimator = Estimator::new(Params::default(), filter).unwrap();
        // The plain quadrotor's description starts its mass error's prior at 0.05 kg.
        let plain_filter = FilterSettings {
            mass_error_sigma: 0.05,
            ..filter
        };
        let mut plain_estimator = Estimator::new(QuadrotorParams::default(), plain_filter).unwrap();
        let h = 0.01;
        let mut last = [0.0, 0.0];
        let mut valid_seen = 0;
        for k in 0..150 {
            let t = k as f64 * h;
            let truth = truth_of(&p, &pm, channels);
            let out = c.step(channels, &truth, last, t, h);
            let reading: Reading = library_sensor.take(&truth).clone();
            assert_eq!(out.readings, reading.values, "{sensor_name}, step {k}");
            assert_eq!(out.valid, reading.valid, "{sensor_name}, step {k}");
            valid_seen += usize::from(reading.valid);
            let e = if plant_name == "QuadLoadPlant" {
                if k > 0 {
                    load_estimator.applied(&last);
                }
                load_estimator.sample(&reading).clone()
            } else {
                if k > 0 {
                    plain_estimator.applied(&last);
                }
                plain_estimator.sample(&reading).clone()
            };
            let layout = quadload_estimation::ekf::Layout {
                dynamic: e.state.len(),
                forces: e.forces.len(),
                channels: channels.len(),
            };
            let n = channels.len().min(e.state.len());
            let n = if plant_name == "QuadLoadPlant" { 8 } else { n };
            // The outputs in the description's order: estimates, forces, mass error,
            // variances of the states, of the forces, of the mass error, NIS.
            let mut expected: Vec<f64> = e.state[..n].to_vec();
            expected.extend(&e.forces);
            expected.push(e.mass_error);
            expected.extend(&e.variances[..n]);
            expected.extend((0..e.forces.len()).map(|i| e.variances[layout.force(i)]));
            expected.push(e.variances[layout.mass_error()]);
            expected.push(e.update.nis);
            assert_eq!(out.estimate, expected, "{estimator_name}, step {k}");
            assert_eq!(out.nis_channels, e.update.taken as i32);
            let u = flip_thrusts(k);
            let thrusts = if plant_name == "QuadLoadPlant" {
                u
            } else {
                [u[0] * 0.5 + 1.0, u[1] * 0.5 + 1.0]
            };
            assert_eq!(
                p.set_real(&vrs(&pm, ["F1".into(), "F2".into()]), &thrusts),
                OK
            );
            assert_eq!(p.do_step(t, h), OK);
            last = thrusts;
        }
        assert!(
            valid_seen > 100 && valid_seen < 145,
            "{valid_seen} valid readings"
        );
    }
}

/// `steps` steps of a sensor and an estimator instance of the load vehicle on a synthetic
/// truth, from step `from`, recording every output.
fn fly(c: &Chain, from: usize, steps: usize) -> Vec<Outputs> {
    (from..from + steps)
        .map(|k| {
            let truth: Vec<f64> = (0..12)
                .map(|i| 0.1 * ((k + i) as f64 * 0.07).sin() + if i == 1 { 0.5 } else { 0.0 })
                .collect();
            let thrusts = [
                2.84 + 0.1 * (k as f64 * 0.1).sin(),
                2.84 - 0.1 * (k as f64 * 0.13).cos(),
            ];
            c.step(&LOAD_CHANNELS, &truth, thrusts, k as f64 * 0.01, 0.01)
        })
        .collect()
}

#[test]
fn resets_and_fmu_states_reproduce_the_outputs_to_the_bit() {
    let (sensor, estimator) = (
        RawFmu::packaged("QuadLoadSensor"),
        RawFmu::packaged("QuadLoadEstimator"),
    );
    let settings = sensor_settings(3);
    let c = chain(&sensor, &estimator, "states", &settings);
    let first = fly(&c, 0, 40);
    let (mut ss, mut es) = (std::ptr::null_mut(), std::ptr::null_mut());
    assert_eq!(c.sensor.get_state(&mut ss), OK);
    assert_eq!(c.estimator.get_state(&mut es), OK);
    let (s_bytes, e_bytes) = (
        c.sensor.serialize(ss).unwrap(),
        c.estimator.serialize(es).unwrap(),
    );
    let rest = fly(&c, 40, 60);
    // In memory.
    assert_eq!(c.sensor.set_state(ss), OK);
    assert_eq!(c.estimator.set_state(es), OK);
    assert_eq!(fly(&c, 40, 60), rest, "restored in memory");
    // Serialized, into fresh instances.
    let other = chain(
        &sensor,
        &estimator,
        "states-other",
        &SensorSettings::default(),
    );
    let (mut ss2, mut es2) = (std::ptr::null_mut(), std::ptr::null_mut());
    assert_eq!(other.sensor.deserialize(&s_bytes, &mut ss2), OK);
    assert_eq!(other.estimator.deserialize(&e_bytes, &mut es2), OK);
    assert_eq!(other.sensor.set_state(ss2), OK);
    assert_eq!(other.estimator.set_state(es2), OK);
    assert_eq!(fly(&other, 40, 60), rest, "deserialized");
    // The restored state serializes to the same bytes.
    let mut again = std::ptr::null_mut();
    assert_eq!(c.estimator.set_state(es), OK);
    assert_eq!(c.estimator.get_state(&mut again), OK);
    assert_eq!(c.estimator.serialize(again).unwrap(), e_bytes);
    // A reset flies the whole flight again.
    for i in [&c.sensor, &c.estimator] {
        assert_eq!(i.reset(), OK);
        assert_eq!(i.setup(None, 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
    }
    set_sensor_parameters(&c.sensor, &c.sm, &settings, true);
    set_sensor_parameters(&c.estimator, &c.em, &settings, false);
    assert_eq!(c.sensor.exit_init(), OK);
    assert_eq!(c.estimator.exit_init(), OK);
    let mut all = fly(&c, 0, 100);
    let second_half = all.split_off(40);
    assert_eq!(all, first, "after a reset");
    assert_eq!(second_half, rest, "after a reset");
    for (i, s) in [
        (&c.sensor, &mut ss),
        (&c.estimator, &mut es),
        (&c.estimator, &mut again),
    ] {
        assert_eq!(i.free_state(s), OK);
    }
    assert_eq!(other.sensor.free_state(&mut ss2), OK);
    assert_eq!(other.estimator.free_state(&mut es2), OK);
}

#[test]
fn long_steps_take_their_samples_and_a_step_across_a_sample_is_refused() {
    let sensor = RawFmu::packaged("QuadLoadSensor");
    let m = sensor.description();
    let settings = SensorSettings {
        seed: 5,
        ..SensorSettings::noise_level(1.0)
    };
    let i = sensor.instantiate("long-steps");
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    set_sensor_parameters(&i, &m, &settings, true);
    assert_eq!(i.exit_init(), OK);
    let truth = vec![0.25; 12];
    let inputs = vrs(&m, LOAD_CHANNELS.iter().map(|c| c.name.to_string()));
    let readings = vrs(&m, LOAD_CHANNELS.iter().map(|c| format!("{}_meas", c.name)));
    assert_eq!(i.set_real(&inputs, &truth), OK);
    // Three periods in one step: samples 0, 1, 2 with the inputs held; sample 3 at 0.03.
    assert_eq!(i.do_step(0.0, 0.03), OK);
    let mut library = Sensor::new(settings, &LOAD_CHANNELS);
    for _ in 0..3 {
        library.take(&truth);
    }
    assert_eq!(i.set_real(&inputs, &truth), OK);
    assert_eq!(i.get_real(&readings).unwrap(), library.take(&truth).values);
    // Half a period, then a step across the next sample instant.
    assert_eq!(i.do_step(0.03, 0.005), OK);
    assert_eq!(i.do_step(0.035, 0.007), ERROR);
    assert!(raw::logged_error(
        "long-steps",
        "crosses the sample instant"
    ));
    // A step of one period from between two sample instants (a fresh instance: the one
    // above failed its step).
    let j = sensor.instantiate("long-steps-between");
    assert_eq!(j.setup(None, 0.0, None), OK);
    assert_eq!(j.enter_init(), OK);
    assert_eq!(j.exit_init(), OK);
    assert_eq!(j.do_step(0.0, 0.005), OK);
    assert_eq!(j.do_step(0.005, 0.01), ERROR);
    assert!(raw::logged_error(
        "long-steps-between",
        "from a sample instant"
    ));
}

#[test]
fn bad_parameters_are_refused_at_initialization_naming_them() {
    // Out of what the parameter's kind allows: refused at initialization, naming it.
    let cases: [(&str, &str, &str, f64, &str); 5] = [
        (
            "QuadLoadSensor",
            "real",
            "sigma_angle",
            -0.1,
            "sigma_angle = -0.1",
        ),
        (
            "QuadrotorSensor",
            "real",
            "bias_rate",
            -1.0,
            "bias_rate = -1",
        ),
        (
            "QuadLoadEstimator",
            "real",
            "force_time_constant",
            0.0,
            "force_time_constant = 0",
        ),
        ("QuadLoadEstimator", "real", "m_Q", 0.0, "m_Q = 0"),
        (
            "QuadrotorEstimator",
            "real",
            "sigma_position",
            -0.01,
            "sigma_position = -0.01",
        ),
    ];
    for (k, (fmu_name, kind, parameter, value, message)) in cases.into_iter().enumerate() {
        let fmu = RawFmu::packaged(fmu_name);
        let m = fmu.description();
        let name = format!("bad-{k}");
        let i = fmu.instantiate(&name);
        assert_eq!(i.enter_init(), OK);
        let set = match kind {
            "real" => i.set_real(&[vr(&m, parameter)], &[value]),
            _ => i.set_integer(&[vr(&m, parameter)], &[value as i32]),
        };
        assert_eq!(set, OK, "{fmu_name}: {parameter}");
        assert_eq!(i.exit_init(), ERROR, "{fmu_name}: {parameter} = {value}");
        assert!(
            raw::logged_error(&name, message),
            "{fmu_name}: {:?}",
            raw::log_of(&name)
        );
    }
    // Outside a declared range (the latency's 0 to 1000, the gate recovery's 0 on): refused
    // when set, naming the variable.
    for (k, (fmu_name, parameter, value)) in [
        ("QuadLoadSensor", "latency", -1),
        ("QuadLoadSensor", "latency", 1001),
        ("QuadLoadEstimator", "gate_recovery", -2),
        ("QuadrotorEstimator", "latency", 5000),
    ]
    .into_iter()
    .enumerate()
    {
        let fmu = RawFmu::packaged(fmu_name);
        let m = fmu.description();
        let name = format!("bad-range-{k}");
        let i = fmu.instantiate(&name);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(
            i.set_integer(&[vr(&m, parameter)], &[value]),
            ERROR,
            "{fmu_name}: {parameter}"
        );
        assert!(
            raw::logged_error(&name, parameter),
            "{fmu_name}: {:?}",
            raw::log_of(&name)
        );
        assert_eq!(i.exit_init(), OK, "the refused value was not taken");
    }
    // A NaN is refused when it is set, an output is never settable.
    let fmu = RawFmu::packaged("QuadLoadEstimator");
    let m = fmu.description();
    let i = fmu.instantiate("bad-nan");
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_real(&[vr(&m, "gate")], &[f64::NAN]), ERROR);
    assert_eq!(i.set_real(&[vr(&m, "y_L_est")], &[1.0]), ERROR);
    assert_eq!(i.set_boolean(&[vr(&m, "initialized")], &[true]), ERROR);
}

fn replace_all(bytes: &[u8], old: &[u8], new: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let mut at = 0;
    let mut found = 0;
    while let Some(p) = out[at..].windows(old.len()).position(|w| w == old) {
        out[at + p..at + p + new.len()].copy_from_slice(new);
        at += p + new.len();
        found += 1;
    }
    assert!(found > 0, "{old:?} not found");
    reseal_state(&mut out);
    out
}

#[test]
fn edited_and_foreign_states_are_refused_with_a_message() {
    let (sensor, estimator) = (
        RawFmu::packaged("QuadLoadSensor"),
        RawFmu::packaged("QuadLoadEstimator"),
    );
    let settings = SensorSettings {
        latency: 37,
        sample_period: 0.0125,
        ..sensor_settings(9)
    };
    let c = chain(&sensor, &estimator, "edited", &settings);
    let (em, sm) = (c.em.clone(), c.sm.clone());
    // Distinctive values to find the fields by.
    assert_eq!(c.estimator.reset(), OK);
    assert_eq!(c.estimator.enter_init(), OK);
    set_sensor_parameters(&c.estimator, &em, &settings, false);
    assert_eq!(
        c.estimator
            .set_real(&[vr(&em, "force_time_constant")], &[1.375]),
        OK
    );
    assert_eq!(c.estimator.exit_init(), OK);
    for k in 0..50 {
        let truth: Vec<f64> = (0..12)
            .map(|i| {
                if i == 3 {
                    12.375
                } else {
                    0.01 * (k + i) as f64
                }
            })
            .collect();
        c.step(
            &LOAD_CHANNELS,
            &truth,
            [2.9, 2.8],
            k as f64 * 0.0125,
            0.0125,
        );
    }
    let bytes = |i: &Instance| {
        let mut s = std::ptr::null_mut();
        assert_eq!(i.get_state(&mut s), OK);
        let b = i.serialize(s).unwrap();
        assert_eq!(i.free_state(&mut s), OK);
        b
    };
    let (s_bytes, e_bytes) = (bytes(&c.sensor), bytes(&c.estimator));
    let cases: Vec<(&RawFmu, Vec<u8>, &str)> = vec![
        // The latency and the delay line's count (both 37) beyond what any sensor holds.
        (
            &sensor,
            replace_all(&s_bytes, &37u32.to_le_bytes(), &(1u32 << 31).to_le_bytes()),
            "at most 1000",
        ),
        (
            &sensor,
            replace_all(&s_bytes, &0.0125f64.to_le_bytes(), &(-1.0f64).to_le_bytes()),
            "sample_period = -1",
        ),
        (
            &sensor,
            replace_all(&s_bytes, &12.375f64.to_le_bytes(), &f64::NAN.to_le_bytes()),
            "finite",
        ),
        (
            &estimator,
            replace_all(&e_bytes, &1.375f64.to_le_bytes(), &0.0f64.to_le_bytes()),
            "force_time_constant = 0",
        ),
        (
            &estimator,
            replace_all(&e_bytes, &37u32.to_le_bytes(), &5000u32.to_le_bytes()),
            "latency",
        ),
        (
            &estimator,
            replace_all(
                &e_bytes,
                &0.0125f64.to_le_bytes(),
                &f64::INFINITY.to_le_bytes(),
            ),
            "sample_period",
        ),
        // A sensor's state is no estimator's.
        (&estimator, s_bytes.clone(), "another FMU"),
        (&sensor, e_bytes.clone(), "another FMU"),
    ];
    for (k, (fmu, changed, message)) in cases.into_iter().enumerate() {
        let name = format!("edited-reader-{k}");
        let reader = fmu.instantiate(&name);
        let mut s = std::ptr::null_mut();
        assert_eq!(reader.deserialize(&changed, &mut s), ERROR, "case {k}");
        assert!(s.is_null());
        assert!(
            raw::logged_error(&name, message),
            "case {k}: {:?}",
            raw::log_of(&name)
        );
    }
    // A truncated state, and the originals accepted.
    let reader = estimator.instantiate("edited-truncated");
    let mut s = std::ptr::null_mut();
    assert_eq!(
        reader.deserialize(&e_bytes[..e_bytes.len() / 2], &mut s),
        ERROR
    );
    assert_eq!(reader.deserialize(&e_bytes, &mut s), OK);
    assert_eq!(reader.free_state(&mut s), OK);
    let _ = sm;
}

#[test]
fn instances_of_another_fmu_and_null_instances_are_refused() {
    let (sensor, estimator, plant) = (
        RawFmu::packaged("QuadLoadSensor"),
        RawFmu::packaged("QuadLoadEstimator"),
        RawFmu::packaged("QuadLoadPlant"),
    );
    for fmu in [&sensor, &estimator] {
        for (function, status) in fmu.null_component_status() {
            assert_eq!(status, ERROR, "{function}(NULL)");
        }
    }
    let p = plant.instantiate("foreign-plant");
    let s = sensor.instantiate("foreign-sensor");
    for (host, guest, what) in [
        (&estimator, p.c, "a plant instance passed to the estimator"),
        (&sensor, p.c, "a plant instance passed to the sensor"),
        (&estimator, s.c, "a sensor instance passed to the estimator"),
    ] {
        let alien = Instance::foreign(host, guest);
        assert_eq!(alien.do_step(0.0, 0.01), ERROR, "{what}");
        assert_eq!(alien.set_real(&[0], &[1.0]), ERROR, "{what}");
        assert!(alien.get_real(&[0]).is_err(), "{what}");
        assert_eq!(alien.reset(), ERROR, "{what}");
        drop(std::mem::ManuallyDrop::into_inner(alien));
    }
    // Still working.
    assert_eq!(s.setup(None, 0.0, None), OK);
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    assert_eq!(s.do_step(0.0, 0.01), OK);
}
