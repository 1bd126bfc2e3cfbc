//! The filter against an independent case: on the load vehicle's model linearized at hover
//! (the physics core's Jacobians, the external forces' columns), the extended Kalman filter
//! is the textbook linear Kalman filter, written here again with matrices (the RK4
//! substeps' transition as a matrix polynomial, the batch update with the gain
//! `P H' (H P H' + R)^-1`), to round-off: mean, covariance and NIS over 300 samples of
//! random readings and commands, with biases, forces and dropped samples.

use nalgebra::{DMatrix, DVector, SMatrix};
use num_dual::DualNum;
use quadload_estimation::channels::{Channel, Kind, PerKind};
use quadload_estimation::ekf::Layout;
use quadload_estimation::{Ekf, FilterSettings, ProcessModel, Reading, SensorSettings};
use quadload_physics::hybrid::Mode;
use quadload_physics::taut::{self, hover_input, StateJacobian};
use quadload_physics::{Params, State};

const CHANNELS: [Channel; 8] = [
    Channel::new("y_L", Kind::Position),
    Channel::new("z_L", Kind::Position),
    Channel::new("phi_L", Kind::Angle),
    Channel::new("phi_Q", Kind::Angle),
    Channel::new("dy_L", Kind::Velocity),
    Channel::new("dz_L", Kind::Velocity),
    Channel::new("dphi_L", Kind::Rate),
    Channel::new("dphi_Q", Kind::Rate),
];
const DRIVEN: [(usize, Kind); 4] = [
    (4, Kind::Velocity),
    (5, Kind::Velocity),
    (6, Kind::Rate),
    (7, Kind::Rate),
];

/// `dx/dt = A (x - x0) + B (u - u0) + G f` around the hover `(x0, u0)`.
#[derive(Clone)]
struct LinearHover {
    a: StateJacobian,
    b: SMatrix<f64, 8, 2>,
    g: SMatrix<f64, 8, 4>,
    u0: [f64; 2],
}

impl LinearHover {
    fn new() -> Self {
        let p = Params::default();
        let x0 = State::zeros();
        let u0 = hover_input(&p);
        let (a, b) = taut::jacobians(&p, &x0, &u0);
        Self {
            a,
            b,
            g: taut::force_jacobian(&p, &x0),
            u0: [u0[0], u0[1]],
        }
    }
}

impl ProcessModel for LinearHover {
    const ESTIMATED: usize = 8;

    fn states(&self) -> &'static [&'static str] {
        &taut::STATE_NAMES
    }

    fn forces(&self) -> &'static [&'static str] {
        &taut::FORCE_NAMES
    }

    fn channels(&self) -> &'static [Channel] {
        &CHANNELS
    }

    fn inputs(&self) -> usize {
        2
    }

    fn state_kind(&self, i: usize) -> Option<Kind> {
        Some(CHANNELS[i].kind)
    }

    fn driven(&self, _mode: Mode) -> &'static [(usize, Kind)] {
        &DRIVEN
    }

    fn derivative<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _mode: Mode,
        s: &[D],
        u: &[f64],
        forces: &[D],
        _mass_error: D,
        out: &mut [D],
    ) {
        for (i, o) in out.iter_mut().enumerate() {
            let mut v = D::from(0.0);
            for (j, x) in s.iter().enumerate() {
                v += *x * self.a[(i, j)];
            }
            for (j, f) in forces.iter().enumerate() {
                v += *f * self.g[(i, j)];
            }
            v += D::from(
                self.b[(i, 0)] * (u[0] - self.u0[0]) + self.b[(i, 1)] * (u[1] - self.u0[1]),
            );
            *o = v;
        }
    }

    fn measure<D: DualNum<Primitive = f64> + Copy>(&self, s: &[D], out: &mut [D]) {
        out.copy_from_slice(s);
    }

    fn guess(&self, z: &[f64], usable: &[bool]) -> Vec<f64> {
        (0..8).map(|i| if usable[i] { z[i] } else { 0.0 }).collect()
    }
}

/// The textbook filter over `z = [x (8), f (4), dm, b (8)]`.
struct LinearKalman {
    x: DVector<f64>,
    p: DMatrix<f64>,
}

/// `z' = M z + c` over one sample: the RK4 substeps of the affine system with the forces
/// held, as a matrix polynomial, then the forces' decay.
fn transition(
    model: &LinearHover,
    settings: &FilterSettings,
    u: &[f64],
    dt: f64,
) -> (DMatrix<f64>, DVector<f64>) {
    let n = 21;
    // Continuous: x' = A x + G f + B (u - u0); f, dm and b constant within the sample.
    let mut a = DMatrix::<f64>::zeros(n, n);
    a.view_mut((0, 0), (8, 8)).copy_from(&model.a);
    a.view_mut((0, 8), (8, 4)).copy_from(&model.g);
    let mut c = DVector::<f64>::zeros(n);
    for i in 0..8 {
        c[i] = model.b[(i, 0)] * (u[0] - model.u0[0]) + model.b[(i, 1)] * (u[1] - model.u0[1]);
    }
    let substeps = (dt / settings.max_substep).ceil().max(1.0) as usize;
    let h = dt / substeps as f64;
    let id = DMatrix::<f64>::identity(n, n);
    let ah = &a * h;
    let ah2 = &ah * &ah;
    let ah3 = &ah2 * &ah;
    let step = &id + &ah + &ah2 / 2.0 + &ah3 / 6.0 + &ah3 * &ah / 24.0;
    let input = (&id + &ah / 2.0 + &ah2 / 6.0 + &ah3 / 24.0) * &c * h;
    let (mut m, mut offset) = (id.clone(), DVector::<f64>::zeros(n));
    for _ in 0..substeps {
        offset = &step * offset + &input;
        m = &step * m;
    }
    let decay = (-dt / settings.force_time_constant).exp();
    for i in 8..12 {
        m.row_mut(i).fill(0.0);
        m[(i, i)] = decay;
        offset[i] = 0.0;
    }
    (m, offset)
}

impl LinearKalman {
    fn predict(&mut self, model: &LinearHover, settings: &FilterSettings, u: &[f64], dt: f64) {
        let (m, offset) = transition(model, settings, u, dt);
        self.x = &m * &self.x + offset;
        let mut q = DMatrix::<f64>::zeros(21, 21);
        for &(i, kind) in &DRIVEN {
            let density = if kind == Kind::Rate {
                settings.process_angular
            } else {
                settings.process_acceleration
            };
            q[(i, i)] = density * density * dt;
        }
        let decay = (-dt / settings.force_time_constant).exp();
        for i in 8..12 {
            q[(i, i)] = settings.force_sigma.powi(2) * (1.0 - decay * decay);
        }
        for c in 0..8 {
            q[(13 + c, 13 + c)] = settings.sensor.bias.get(CHANNELS[c].kind).powi(2) * dt;
        }
        self.p = &m * &self.p * m.transpose() + q;
    }

    fn update(&mut self, settings: &FilterSettings, z: &[f64]) -> f64 {
        let mut h = DMatrix::<f64>::zeros(8, 21);
        let mut r = DMatrix::<f64>::zeros(8, 8);
        for c in 0..8 {
            h[(c, c)] = 1.0;
            h[(c, 13 + c)] = 1.0;
            r[(c, c)] = settings.sensor.sigma.get(CHANNELS[c].kind).powi(2);
        }
        let innovation = DVector::from_column_slice(z) - &h * &self.x;
        let s = &h * &self.p * h.transpose() + r;
        let s_inv = s.clone().try_inverse().expect("S is positive definite");
        let k = &self.p * h.transpose() * &s_inv;
        self.x += &k * &innovation;
        self.p = (DMatrix::<f64>::identity(21, 21) - &k * &h) * &self.p;
        (innovation.transpose() * s_inv * &innovation)[0]
    }
}

fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn the_filter_on_the_linearized_hover_is_the_linear_kalman_filter() {
    let model = LinearHover::new();
    let settings = FilterSettings {
        sensor: SensorSettings {
            bias: PerKind([0.01, 0.002, 0.02, 0.05]),
            ..SensorSettings::noise_level(1.0)
        },
        // No gate: the linear filter takes every sample.
        gate: 0.0,
        ..FilterSettings::default()
    };
    let first = Reading {
        values: vec![0.01, -0.02, 0.005, 0.0, 0.1, 0.0, -0.05, 0.02],
        valid: true,
    };
    let mut ekf = Ekf::prior(model.clone(), settings, &first);
    assert_eq!(Layout::of(&model).len(), 21);
    let mut kalman = LinearKalman {
        x: ekf.x.clone(),
        p: ekf.p.clone(),
    };
    let nis = ekf.update(&first).nis;
    let reference_nis = kalman.update(&settings, &first.values);
    assert!(
        (nis - reference_nis).abs() < 1e-9 * reference_nis.max(1.0),
        "{nis} {reference_nis}"
    );
    let dt = settings.sensor.sample_period;
    let (mut worst_x, mut worst_p, mut worst_nis) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..300u64 {
        let u = [
            model.u0[0] + 0.3 * quadload_noise::standard_normal(1, k, 0),
            model.u0[1] + 0.3 * quadload_noise::standard_normal(1, k, 1),
        ];
        ekf.predict(&u, dt);
        kalman.predict(&model, &settings, &u, dt);
        let values: Vec<f64> = (0..8)
            .map(|c| kalman.x[c] + 0.02 * quadload_noise::standard_normal(2, k, c as u64))
            .collect();
        // Every seventh sample is lost: a prediction alone.
        if k % 7 != 0 {
            let report = ekf.update(&Reading {
                values: values.clone(),
                valid: true,
            });
            assert_eq!(report.taken, 8);
            let reference = kalman.update(&settings, &values);
            worst_nis = worst_nis.max((report.nis - reference).abs() / reference);
        }
        worst_x = worst_x.max((&ekf.x - &kalman.x).amax() / kalman.x.amax());
        worst_p = worst_p.max(relative(&ekf.p, &kalman.p));
    }
    eprintln!("largest relative differences: mean {worst_x:.1e}, covariance {worst_p:.1e}, NIS {worst_nis:.1e}");
    assert!(worst_x < 1e-10, "mean: {worst_x:e}");
    assert!(worst_p < 1e-10, "covariance: {worst_p:e}");
    assert!(worst_nis < 1e-9, "NIS: {worst_nis:e}");
    // The filter learned something: the forces and biases are no longer at their priors.
    let force = Layout::of(&model).force(0);
    assert!(ekf.p[(force, force)] < 0.5 * settings.force_sigma.powi(2));
}
