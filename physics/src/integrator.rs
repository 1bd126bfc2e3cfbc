//! Adaptive Dormand-Prince 5(4) integrator with dense output and event location.
//!
//! The algorithm of MATLAB's `ode45` (Dormand & Prince 1980; step control and the order-4
//! continuous extension as in Hairer, Norsett & Wanner, *Solving ODEs I*, code `DOPRI5`).
//! Written here rather than taken from a crate because the hybrid plant needs event location
//! on the dense output (switching times of the cable), which the available crates do not offer.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector};
use thiserror::Error;

/// Error-control and step-size settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (in units of the independent variable).
    pub h_max: f64,
    /// Most steps (accepted and rejected) in one call of [`Dopri5::integrate`].
    pub max_steps: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            h_max: f64::INFINITY,
            max_steps: 100_000,
        }
    }
}

impl Settings {
    /// The defaults with `rtol = atol = tolerance` (how the plant FMUs apply the tolerance
    /// in force).
    pub fn with_tolerance(tolerance: f64) -> Self {
        Self {
            rtol: tolerance,
            atol: tolerance,
            ..Self::default()
        }
    }
}

/// Counters, accumulated over the life of the integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

/// Why an integration could not continue.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum IntegrateError {
    #[error("the solution became non-finite (NaN or infinite) at t = {t}")]
    NonFinite { t: f64 },
    #[error("step size {h:e} became too small at t = {t} (stiff or singular dynamics?)")]
    StepTooSmall { t: f64, h: f64 },
    #[error("more than {max_steps} steps between t = {t0} and t = {t1}")]
    TooManySteps { t0: f64, t1: f64, max_steps: usize },
    #[error("invalid tolerance or interval: {0}")]
    Invalid(&'static str),
    /// The hybrid plant's mode switched more often in one step than it allows: every phase
    /// of the cable has a positive length, so only an input that turns the tension through
    /// zero this often gets here.
    #[error("more than {switches} cable switches (slack/taut) between t = {t0} and t = {t1} (taut-mode tension {tension:e} N at the last one): the input turns the cable's tension through zero faster than any physical flight (Zeno behaviour of a pathological input), refused")]
    Zeno {
        switches: usize,
        t0: f64,
        t1: f64,
        tension: f64,
    },
}

/// Where an integration stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum StopOf<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// The end of the interval was reached.
    Reached(OVector<f64, D>),
    /// The event function crossed zero at `t`, before the end of the interval, or the step
    /// observer asked to stop after the step that ended at `t`.
    Event { t: f64, y: OVector<f64, D> },
}

/// [`StopOf`] for a state of `N` components known at compile time.
pub type Stop<const N: usize> = StopOf<Const<N>>;

impl<const N: usize> Copy for StopOf<Const<N>> {}

/// An event function and its trigger level: the integration stops at the located zero of
/// `g(t, y)` once `g` has fallen below `-trigger` at the end of a step. The small trigger
/// level keeps round-off around an exact zero (free fall: tension exactly zero) from
/// firing events; the location itself is of the zero crossing.
pub struct EventOf<'a, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub g: &'a mut dyn FnMut(f64, &OVector<f64, D>) -> f64,
    pub trigger: f64,
}

/// [`EventOf`] for a state of `N` components known at compile time.
pub type Event<'a, const N: usize> = EventOf<'a, Const<N>>;

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// The order-4 continuous extension over one accepted step.
#[derive(Clone, Debug)]
pub struct DenseStep<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub t0: f64,
    pub h: f64,
    r: [OVector<f64, D>; 5],
}

impl<D: Dim> DenseStep<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The interpolated solution at `t` in `[t0, t0 + h]`.
    pub fn eval(&self, t: f64) -> OVector<f64, D> {
        let theta = (t - self.t0) / self.h;
        let theta1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.r;
        r1 + (r2 + (r3 + (r4 + r5 * theta1) * theta) * theta1) * theta
    }
}

/// One Dormand-Prince stepper. It remembers its last step size so that consecutive calls
/// (one per communication step) start where the previous one left off. The state's size is
/// a type (`Const<N>`: [`Dopri5`], the plants' hot path, on the stack) or known at run time
/// (`Dyn`: [`Dopri5Dyn`], for the master's Model Exchange FMUs); the arithmetic is the same.
#[derive(Clone, Debug)]
pub struct DormandPrince<D: Dim> {
    pub settings: Settings,
    pub stats: Stats,
    h_next: Option<f64>,
    dim: std::marker::PhantomData<D>,
}

/// [`DormandPrince`] for a state of `N` components known at compile time.
pub type Dopri5<const N: usize> = DormandPrince<Const<N>>;
/// [`DormandPrince`] for a state whose size is known at run time.
pub type Dopri5Dyn = DormandPrince<Dyn>;

impl<D: Dim> DormandPrince<D>
where
    DefaultAllocator: Allocator<D>,
{
    pub fn new(settings: Settings) -> Self {
        Self {
            settings,
            stats: Stats::default(),
            h_next: None,
            dim: std::marker::PhantomData,
        }
    }

    /// Forgets the remembered step size (after a discontinuity of the solution).
    pub fn restart(&mut self) {
        self.h_next = None;
    }

    /// The step size the next call will try first, if one is remembered.
    pub fn next_step_size(&self) -> Option<f64> {
        self.h_next
    }

    /// Sets the remembered step size (used when restoring a saved integrator).
    pub fn set_next_step_size(&mut self, h: Option<f64>) {
        self.h_next = h.filter(|h| h.is_finite() && *h > 0.0);
    }

    fn error_scale(&self, a: &OVector<f64, D>, b: &OVector<f64, D>) -> OVector<f64, D> {
        a.zip_map(b, |x, y| {
            self.settings.atol + self.settings.rtol * x.abs().max(y.abs())
        })
    }

    /// Initial step size (Hairer's `HINIT`).
    fn initial_step<F>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &OVector<f64, D>,
        k1: &OVector<f64, D>,
        span: f64,
    ) -> f64
    where
        F: FnMut(f64, &OVector<f64, D>) -> OVector<f64, D>,
    {
        let sc = self.error_scale(y0, y0);
        let n = y0.len() as f64;
        let rms = |v: &OVector<f64, D>| (v.component_div(&sc).norm_squared() / n).sqrt();
        let d0 = rms(y0);
        let d1 = rms(k1);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(span).min(self.settings.h_max);
        let y1 = y0 + k1 * h0;
        let k2 = f(t0 + h0, &y1);
        self.stats.evaluations += 1;
        let d2 = rms(&(k2 - k1)) / h0;
        let dmax = d1.max(d2);
        let h1 = if dmax <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dmax).powf(0.2)
        };
        (100.0 * h0).min(h1).min(span).min(self.settings.h_max)
    }

    /// Integrates `dy/dt = f(t, y)` from `(t0, y0)` to `t1 > t0`, stopping early at the first
    /// zero crossing of the event function if one is given.
    pub fn integrate<F>(
        &mut self,
        f: F,
        t0: f64,
        y0: OVector<f64, D>,
        t1: f64,
        event: Option<EventOf<'_, D>>,
    ) -> Result<StopOf<D>, IntegrateError>
    where
        F: FnMut(f64, &OVector<f64, D>) -> OVector<f64, D>,
    {
        self.integrate_observed(f, t0, y0, t1, event, &mut |_, _| false)
    }

    /// As [`DormandPrince::integrate`], calling `observer(t, y)` after every accepted step
    /// that ends before `t1` and before an event; the integration stops there
    /// ([`StopOf::Event`] at that step's end) when it returns `true`. A Model Exchange host
    /// calls `fmi2CompletedIntegratorStep` here, which may ask for a step event.
    pub fn integrate_observed<F>(
        &mut self,
        mut f: F,
        t0: f64,
        y0: OVector<f64, D>,
        t1: f64,
        mut event: Option<EventOf<'_, D>>,
        observer: &mut dyn FnMut(f64, &OVector<f64, D>) -> bool,
    ) -> Result<StopOf<D>, IntegrateError>
    where
        F: FnMut(f64, &OVector<f64, D>) -> OVector<f64, D>,
    {
        let s = self.settings;
        if !(s.rtol > 0.0 && s.atol > 0.0 && s.rtol.is_finite() && s.atol.is_finite()) {
            return Err(IntegrateError::Invalid("tolerances must be finite and > 0"));
        }
        if !(t1 > t0 && t0.is_finite() && t1.is_finite()) {
            return Err(IntegrateError::Invalid(
                "the interval must be finite with t1 > t0",
            ));
        }
        let mut t = t0;
        let mut y = y0;
        let mut k1 = f(t, &y);
        self.stats.evaluations += 1;
        if !k1.iter().all(|v| v.is_finite()) {
            return Err(IntegrateError::NonFinite { t });
        }
        let mut h = match self.h_next {
            Some(h) => h.min(s.h_max),
            None => self.initial_step(&mut f, t0, &y, &k1, t1 - t0),
        };
        let n = y.len() as f64;
        let mut g_prev = event.as_mut().map(|e| (e.g)(t, &y));
        let mut last_rejected = false;
        let mut steps = 0usize;
        loop {
            steps += 1;
            if steps > s.max_steps {
                return Err(IntegrateError::TooManySteps {
                    t0,
                    t1,
                    max_steps: s.max_steps,
                });
            }
            // Land exactly on t1; a last step only slightly shorter than h is stretched to it.
            let remaining = t1 - t;
            let (h_try, last) = if h >= remaining * (1.0 - 1e-12) {
                (remaining, true)
            } else {
                (h, false)
            };
            if h_try <= 1e-14 * t.abs().max(1.0) && !last {
                return Err(IntegrateError::StepTooSmall { t, h: h_try });
            }
            let k2 = f(t + C2 * h_try, &(&y + &k1 * (A21 * h_try)));
            let k3 = f(t + C3 * h_try, &(&y + (&k1 * A31 + &k2 * A32) * h_try));
            let k4 = f(
                t + C4 * h_try,
                &(&y + (&k1 * A41 + &k2 * A42 + &k3 * A43) * h_try),
            );
            let k5 = f(
                t + C5 * h_try,
                &(&y + (&k1 * A51 + &k2 * A52 + &k3 * A53 + &k4 * A54) * h_try),
            );
            let k6 = f(
                t + h_try,
                &(&y + (&k1 * A61 + &k2 * A62 + &k3 * A63 + &k4 * A64 + &k5 * A65) * h_try),
            );
            let y_new = &y + (&k1 * A71 + &k3 * A73 + &k4 * A74 + &k5 * A75 + &k6 * A76) * h_try;
            let k7 = f(t + h_try, &y_new);
            self.stats.evaluations += 6;
            let err_vec = (&k1 * E1 + &k3 * E3 + &k4 * E4 + &k5 * E5 + &k6 * E6 + &k7 * E7) * h_try;
            let sc = self.error_scale(&y, &y_new);
            let err = (err_vec.component_div(&sc).norm_squared() / n).sqrt();
            if !err.is_finite() {
                if !y_new.iter().all(|v| v.is_finite()) && h_try < 1e-10 {
                    return Err(IntegrateError::NonFinite { t });
                }
                self.stats.rejected += 1;
                h = h_try * FAC_MIN;
                last_rejected = true;
                continue;
            }
            let fac = (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX);
            if err > 1.0 {
                self.stats.rejected += 1;
                h = h_try * fac.min(1.0);
                last_rejected = true;
                continue;
            }
            // Accepted.
            self.stats.accepted += 1;
            let mut h_proposed =
                (h_try * if last_rejected { fac.min(1.0) } else { fac }).min(s.h_max);
            if last && h_try < h {
                // A step shortened to land on t1 says little about the natural step size.
                h_proposed = h_proposed.max(h);
            }
            last_rejected = false;
            let t_new = if last { t1 } else { t + h_try };

            if let (Some(ev), Some(ga)) = (event.as_mut(), g_prev) {
                let gb = (ev.g)(t_new, &y_new);
                if gb < -ev.trigger {
                    let ydiff = &y_new - &y;
                    let bspl = &k1 * h_try - &ydiff;
                    let r4 = &ydiff - &k7 * h_try - &bspl;
                    let r5 =
                        (&k1 * D1 + &k3 * D3 + &k4 * D4 + &k5 * D5 + &k6 * D6 + &k7 * D7) * h_try;
                    let dense = DenseStep {
                        t0: t,
                        h: h_try,
                        r: [y, ydiff, bspl, r4, r5],
                    };
                    let (te, ye) = locate_zero(&mut *ev.g, &dense, t, ga, t_new, gb);
                    self.h_next = Some(h_proposed);
                    return Ok(StopOf::Event { t: te, y: ye });
                }
                g_prev = Some(gb);
            }

            t = t_new;
            y = y_new;
            k1 = k7;
            h = h_proposed;
            if last {
                self.h_next = Some(h);
                return Ok(StopOf::Reached(y));
            }
            if observer(t, &y) {
                self.h_next = Some(h);
                return Ok(StopOf::Event { t, y });
            }
        }
    }
}

/// Zero of the event function on the dense output of one step, by the Illinois variant of
/// regula falsi, given `g(ta) >= -trigger` and `g(tb) < -trigger`. A step that starts on or
/// beyond the boundary (`g(ta) <= 0`) stops at its start only if `g` does not come back above
/// zero inside it; where it does (a phase that began on its boundary and left it, as a slack
/// cable whose bodies first come closer), the fall after that is the event.
fn locate_zero<D: Dim>(
    g: &mut dyn FnMut(f64, &OVector<f64, D>) -> f64,
    dense: &DenseStep<D>,
    mut ta: f64,
    mut ga: f64,
    mut tb: f64,
    mut gb: f64,
) -> (f64, OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    if ga <= 0.0 {
        match excursion_above_zero(g, dense, ta, tb, gb) {
            Some(bracket) => (ta, ga, tb, gb) = bracket,
            None => return (ta, dense.eval(ta)),
        }
    }
    let tol = 4.0 * f64::EPSILON * tb.abs().max(1.0);
    let mut side = 0i8;
    for _ in 0..100 {
        if (tb - ta).abs() <= tol {
            break;
        }
        let tm = (ta * gb - tb * ga) / (gb - ga);
        let tm = if tm > ta && tm < tb {
            tm
        } else {
            0.5 * (ta + tb)
        };
        let gm = g(tm, &dense.eval(tm));
        if gm == 0.0 {
            return (tm, dense.eval(tm));
        }
        if gm > 0.0 {
            ta = tm;
            ga = gm;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            tb = tm;
            gb = gm;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
    }
    // The point just past the crossing, so that the new mode starts where the old one ended.
    (tb, dense.eval(tb))
}

/// Samples of the dense output at which [`excursion_above_zero`] looks for `g > 0`: dense
/// near the step's start (halving down to 2^-40 of the step), then evenly over it.
const EXCURSION_HALVINGS: i32 = 40;
const EXCURSION_EVEN_SAMPLES: usize = 32;

/// For a step that starts with `g(ta) <= 0`: the first sample where `g > 0` and the first
/// later sample (or `tb`) where `g < 0`, as a bracket `(ta', g(ta'), tb', g(tb'))` of a fall
/// through zero; `None` if no sample is above zero.
fn excursion_above_zero<D: Dim>(
    g: &mut dyn FnMut(f64, &OVector<f64, D>) -> f64,
    dense: &DenseStep<D>,
    ta: f64,
    tb: f64,
    gb: f64,
) -> Option<(f64, f64, f64, f64)>
where
    DefaultAllocator: Allocator<D>,
{
    let span = tb - ta;
    let mut times: Vec<f64> = (1..=EXCURSION_HALVINGS)
        .rev()
        .map(|k| ta + span * 0.5f64.powi(k))
        .chain(
            (1..EXCURSION_EVEN_SAMPLES)
                .map(|i| ta + span * i as f64 / EXCURSION_EVEN_SAMPLES as f64),
        )
        .filter(|t| *t > ta && *t < tb)
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut above: Option<(f64, f64)> = None;
    for t in times {
        let value = g(t, &dense.eval(t));
        match above {
            None if value > 0.0 => above = Some((t, value)),
            Some((t_above, g_above)) if value < 0.0 => return Some((t_above, g_above, t, value)),
            _ => {}
        }
    }
    above.map(|(t_above, g_above)| (t_above, g_above, tb, gb))
}
