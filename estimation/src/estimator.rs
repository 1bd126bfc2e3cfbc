//! The estimator of a closed loop: the filter fed, sample by sample, the sensor's readings
//! and the commands applied, with the sensor's latency undone, giving the estimate at each
//! sample's own time.
//!
//! At sample `k` the reading delivered measures the state of sample `m = k - latency`. The
//! filter runs at `m`: it predicts from `m - 1` with the command applied then and updates
//! with the reading; the estimate at `k` is the filter's copy predicted on through the
//! commands of samples `m .. k - 1` (so the delay costs the estimate the information of the
//! last `latency` samples, and no bias). Before the first valid reading there is no
//! estimate (the output is zero, [`Estimate::initialized`] false); the first valid reading
//! starts the filter from its prior ([`Ekf::prior`]). A filter that diverges (readings its
//! model cannot reconcile, a number no longer finite) starts again from the next valid
//! reading, counted in [`Estimator::restarts`]: its output stays finite whatever it is fed.
//!
//! What must hold (tests): a reading of sample `m` updates the filter at `m` only (with a
//! latency the estimate equals the one without latency fed the same readings `latency`
//! samples earlier, predicted on); every sample is a function of what came before
//! (readings and commands), so a copy continues as the original to the bit.

use std::collections::VecDeque;

use quadload_physics::hybrid::Mode;

use crate::ekf::{Ekf, FilterError, FilterSettings, Update};
use crate::model::ProcessModel;
use crate::sensor::Reading;

/// What the estimator gives at a sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Whether a valid reading has arrived yet.
    pub initialized: bool,
    /// The dynamic state at the sample's time.
    pub state: Vec<f64>,
    /// The cable's mode (always taut for a vehicle without one).
    pub mode: Mode,
    pub forces: Vec<f64>,
    pub mass_error: f64,
    /// The covariance's diagonal at the sample's time (the filter's state order).
    pub variances: Vec<f64>,
    /// The last update's report (of the reading delivered at this sample).
    pub update: Update,
}

/// The estimator (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimator<M: ProcessModel> {
    pub model: M,
    pub settings: FilterSettings,
    /// The filter at the sample the last reading measured, once started.
    pub filter: Option<Ekf<M>>,
    /// The number of the next sample.
    pub sample: u64,
    /// The commands applied from the last `latency + 1` samples, oldest first.
    pub commands: VecDeque<Vec<f64>>,
    pub output: Estimate,
    /// How often the filter diverged and started again.
    pub restarts: u32,
}

impl<M: ProcessModel> Estimator<M> {
    pub fn new(model: M, settings: FilterSettings) -> Result<Self, FilterError> {
        settings.validate()?;
        let output = Self::blank(&model);
        Ok(Self {
            model,
            settings,
            filter: None,
            sample: 0,
            commands: VecDeque::new(),
            output,
            restarts: 0,
        })
    }

    fn blank(model: &M) -> Estimate {
        let n = crate::ekf::Layout::of(model).len();
        Estimate {
            initialized: false,
            state: vec![0.0; model.states().len()],
            mode: Mode::Taut,
            forces: vec![0.0; model.forces().len()],
            mass_error: 0.0,
            variances: vec![0.0; n],
            update: Update::default(),
        }
    }

    /// Back to before the first sample (a reset).
    pub fn restart(&mut self) {
        self.filter = None;
        self.sample = 0;
        self.commands.clear();
        self.output = Self::blank(&self.model);
        self.restarts = 0;
    }

    fn latency(&self) -> usize {
        self.settings.sensor.latency as usize
    }

    /// The command applied from `samples_ago` samples before the current one (1: the last).
    fn command(&self, samples_ago: usize) -> Option<&[f64]> {
        let n = self.commands.len();
        (samples_ago >= 1 && samples_ago <= n).then(|| self.commands[n - samples_ago].as_slice())
    }

    /// Takes the reading delivered at the current sample and gives the estimate at its time.
    pub fn sample(&mut self, reading: &Reading) -> &Estimate {
        let dt = self.settings.sensor.sample_period;
        let latency = self.latency();
        let mut update = match &mut self.filter {
            Some(_) => {
                // From sample m - 1 (the last reading's) to m, with the command applied then.
                let command = self
                    .command(latency + 1)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_else(|| vec![0.0; self.model.inputs()]);
                let filter = self.filter.as_mut().expect("just matched");
                filter.predict(&command, dt);
                filter.update(reading)
            }
            None => Update::default(),
        };
        if self.filter.as_ref().is_some_and(|f| !f.is_sound()) {
            self.filter = None;
            self.restarts += 1;
        }
        if self.filter.is_none() && reading.valid {
            let mut filter = Ekf::prior(self.model.clone(), self.settings, reading);
            update = filter.update(reading);
            self.filter = filter.is_sound().then_some(filter);
        }
        self.output = match &self.filter {
            None => Self::blank(&self.model),
            Some(filter) => {
                let mut ahead = filter.clone();
                for ago in (1..=latency).rev() {
                    if let Some(command) = self.command(ago) {
                        ahead.predict(command, dt);
                    }
                }
                // A prediction over the delay that diverges gives the filter's own estimate.
                let ahead = if ahead.is_sound() { &ahead } else { filter };
                Estimate {
                    initialized: true,
                    state: ahead.dynamic().to_vec(),
                    mode: ahead.mode,
                    forces: ahead.forces().to_vec(),
                    mass_error: ahead.mass_error(),
                    variances: ahead.variances(),
                    update,
                }
            }
        };
        self.sample += 1;
        &self.output
    }

    /// Records the command applied from the current sample (call after [`Self::sample`]).
    pub fn applied(&mut self, u: &[f64]) {
        self.commands.push_back(u.to_vec());
        while self.commands.len() > self.latency() + 1 {
            self.commands.pop_front();
        }
    }
}
