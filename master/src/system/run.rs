//! Running a checked system with a fixed communication step, as
//! `fmpy.ssp.simulation.simulate_ssp` does (see [`crate::system`] for the sequence). Every
//! FMU call goes through [`crate::instance`]; the loop itself only copies connector values.
//!
//! What must hold: the time is accumulated as fmpy accumulates it (`time += h`); every
//! connector value starts at 0.0 (Jacobi, as fmpy) or at the initial outputs it is connected
//! to (Gauss-Seidel); the first row is the initial state and every row holds the time of the
//! state it holds (fmpy labels a step's row with its *start*); the timed variant differs from
//! the plain one only by the clock reads (a const parameter, so the plain loop has none).

use std::time::{Duration, Instant};

use crate::calls::{CallError, Status};
use crate::error::MasterError;
use crate::exchange::{Exchange, RunError};
use crate::fmu::Interface;
use crate::result::{SimulationResult, StopReason};
use crate::single::{instantiate_co_simulation, CoSimulationMode, MODEL_EXCHANGE_TOLERANCE};
use crate::system::drive::Drive;
use crate::system::options::{Stepping, SystemOptions, Timing};
use crate::system::structure::{Component, ConnectorKind, System};
use crate::unit::{self, CoSimulation, Common, ModelExchange, Refs};
use crate::variable::{VarType, Variable};

impl System {
    /// Start, stop and step: the options, else the SSD, else fmpy's defaults (0, 1, stop/100).
    pub fn experiment(&self, options: &SystemOptions) -> Result<(f64, f64, f64), MasterError> {
        let start = options.start_time.or(self.default_start).unwrap_or(0.0);
        let stop = options.stop_time.or(self.default_stop).unwrap_or(1.0);
        let step = options.step.or(self.default_step).unwrap_or(stop * 1e-2);
        if !start.is_finite() || !stop.is_finite() || stop < start {
            return Err(MasterError::Experiment(format!(
                "start time {start} and stop time {stop} must be finite, stop >= start"
            )));
        }
        if !(step > 0.0 && step.is_finite()) {
            return Err(MasterError::Experiment(format!(
                "the step {step} must be positive and finite"
            )));
        }
        Ok((start, stop, step))
    }

    /// Runs the system (see the module documentation of [`crate::system`]).
    pub fn simulate(
        &self,
        options: &SystemOptions,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<SimulationResult, MasterError> {
        self.run::<false>(options, progress).map(|(r, _)| r)
    }

    /// As [`System::simulate`], also timing the loop and the FMU calls in it.
    pub fn simulate_timed(
        &self,
        options: &SystemOptions,
    ) -> Result<(SimulationResult, Timing), MasterError> {
        self.run::<true>(options, &mut |_, _| {})
    }

    fn run<const TIMED: bool>(
        &self,
        options: &SystemOptions,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<(SimulationResult, Timing), MasterError> {
        let (start, stop, h) = self.experiment(options)?;
        crate::logger::install();
        let mut timing = Timing::default();
        let mut frame = Frame::new(self, options, start, stop, h);
        // Instantiate and initialize each component in turn (as fmpy).
        let t_init = Instant::now();
        let mut runs: Vec<Run> = Vec::with_capacity(self.components.len());
        for (ci, comp) in self.components.iter().enumerate() {
            let mut run = Run::new(
                comp,
                Unit::instantiate(comp, options.debug_logging)?,
                frame.base[ci],
            );
            if let Err(failed) = run
                .initialize(comp, start, &comp.parameters)
                .and_then(|()| {
                    run.read_outputs::<false>(&mut frame.values, &mut timing.init_time)
                        .map_err(RunError::Call)
                })
            {
                return Err(run.fail(&comp.name, failed, start, frame.result));
            }
            runs.push(run);
        }
        timing.init_time = t_init.elapsed();
        self.advance::<TIMED>(&mut runs, frame, options, timing, progress, &[])
    }

    /// The communication steps from `start` to `stop` of initialized components, recording
    /// every row, then `fmi2Terminate` (shared by [`System::simulate`] and the sessions).
    pub(crate) fn advance<const TIMED: bool>(
        &self,
        runs: &mut [Run],
        frame: Frame,
        options: &SystemOptions,
        mut timing: Timing,
        progress: &mut dyn FnMut(f64, f64),
        drives: &[Drive<'_>],
    ) -> Result<(SimulationResult, Timing), MasterError> {
        let Frame {
            mut result,
            mut values,
            links,
            span: (start, stop, h),
            ..
        } = frame;
        // Step order and, for Gauss-Seidel, the connections leaving each component.
        let order: Vec<usize> = match options.stepping {
            Stepping::Jacobi => (0..runs.len()).collect(),
            Stepping::GaussSeidel => {
                let mut order = Vec::new();
                for c in &self.connections {
                    for ci in [c.from.0, c.to.0] {
                        if !order.contains(&ci) {
                            order.push(ci);
                        }
                    }
                }
                for ci in 0..runs.len() {
                    if !order.contains(&ci) {
                        order.push(ci);
                    }
                }
                order
            }
        };
        let outgoing: Vec<Vec<(usize, usize)>> = (0..runs.len())
            .map(|ci| {
                self.connections
                    .iter()
                    .zip(&links)
                    .filter(|(c, _)| c.from.0 == ci)
                    .map(|(_, l)| *l)
                    .collect()
            })
            .collect();
        let gauss_seidel = options.stepping == Stepping::GaussSeidel;
        if gauss_seidel {
            // Each component's first step sees the initial outputs it is connected to. Jacobi
            // keeps fmpy's convention: every connector starts at zero.
            for &(a, b) in &links {
                values[b] = values[a];
            }
        }
        // The result file exists from here on, once every component has initialized (a
        // failure before leaves no file).
        if let Some(path) = &options.stream_to {
            result.stream_to(path)?;
        }
        for d in drives {
            values[d.connector] = (d.signal)(start);
        }
        // The first row is the initial state: the outputs after initialization at the start
        // time, and the inputs as they were then (Gauss-Seidel: the initial outputs they are
        // connected to; Jacobi: zero).
        let mut row = Vec::with_capacity(1 + values.len());
        row.push(start);
        row.extend_from_slice(&values);
        result.push_row(&row);

        let t_loop = Instant::now();
        let mut time = start;
        let mut failure: Option<(usize, RunError)> = None;
        'steps: while time < stop && !result.stream_failed() {
            for &ci in &order {
                let run = &mut runs[ci];
                if let Err(failed) = run.step::<TIMED>(&mut values, time, h, &mut timing.fmu_time) {
                    failure = Some((ci, failed));
                    break 'steps;
                }
                if gauss_seidel {
                    for &(a, b) in &outgoing[ci] {
                        values[b] = values[a];
                    }
                }
            }
            if !gauss_seidel {
                for &(a, b) in &links {
                    values[b] = values[a];
                }
            }
            time += h;
            // A driven input holds its value at a step's start over the step; the row shows
            // it at the row's time.
            for d in drives {
                values[d.connector] = (d.signal)(time);
            }
            // Labelled with the time of the state it holds: the end of the step (fmpy's
            // simulate_ssp labels it with the step's start).
            row.clear();
            row.push(time);
            row.extend_from_slice(&values);
            result.push_row(&row);
            timing.steps += 1;
            progress(time, stop);
        }
        timing.loop_time = t_loop.elapsed();

        if let Some((ci, failed)) = failure {
            if matches!(failed, RunError::Call((_, Status::Discard))) {
                result.stop_reason = StopReason::Discarded {
                    last_successful_time: time,
                };
            } else {
                // The rows so far stay in the file; a write error is secondary to the FMU's.
                let _ = result.finish_stream();
                let name = &self.components[ci].name;
                return Err(runs[ci].fail(name, failed, time, result));
            }
        }
        result.finish_stream()?;
        for run in runs.iter_mut() {
            run.terminate(time, &result)?;
        }
        Ok((result, timing))
    }
}

/// What a run records into and copies between: the result table, the connector values, each
/// component's first connector index, and the connections as pairs of connector indices.
pub(crate) struct Frame {
    pub(crate) result: SimulationResult,
    pub(crate) values: Vec<f64>,
    pub(crate) base: Vec<usize>,
    links: Vec<(usize, usize)>,
    /// Start, stop and communication step of the run.
    span: (f64, f64, f64),
}

impl Frame {
    pub(crate) fn new(
        system: &System,
        options: &SystemOptions,
        start: f64,
        stop: f64,
        h: f64,
    ) -> Frame {
        let names = system.column_names();
        let mut types = vec![VarType::Real; system.system_connectors.len()];
        for c in &system.components {
            types.extend(c.connectors.iter().map(|k| k.ty));
        }
        let mut result = SimulationResult::new(names, types);
        result.warnings = system.warnings.clone();
        if options.stream_to.is_none() {
            let expected_rows = ((stop - start) / h).ceil().max(0.0) as usize + 2;
            result
                .data
                .reserve(expected_rows.min(1_000_000) * result.width());
        }
        // Global connector indices (into `values`).
        let mut offset = system.system_connectors.len();
        let mut base = Vec::with_capacity(system.components.len());
        for c in &system.components {
            base.push(offset);
            offset += c.connectors.len();
        }
        let global = |(ci, ki): (usize, usize)| base[ci] + ki;
        let links = system
            .connections
            .iter()
            .map(|c| (global(c.from), global(c.to)))
            .collect();
        Frame {
            result,
            values: vec![0.0f64; offset],
            base,
            links,
            span: (start, stop, h),
        }
    }
}

/// How a component advances over a communication step.
pub(crate) enum Unit {
    /// The FMU's step (fmi2DoStep, fmi3DoStep).
    CoSimulation(Box<dyn CoSimulation>),
    /// Integrated by the master.
    ModelExchange(Exchange),
}

impl Unit {
    /// Reset: back to the state after instantiation (refused after Fatal).
    pub(crate) fn reset(&mut self) -> Result<(), CallError> {
        unit::reset(self.common())
    }

    fn common(&mut self) -> &mut dyn Common {
        match self {
            Unit::CoSimulation(instance) => &mut **instance,
            Unit::ModelExchange(exchange) => &mut *exchange.instance,
        }
    }

    /// Instantiation for the component's interface and version.
    pub(crate) fn instantiate(comp: &Component, debug_logging: bool) -> Result<Unit, MasterError> {
        Ok(match comp.fmu.interface {
            Interface::CoSimulation => Unit::CoSimulation(instantiate_co_simulation(
                &comp.fmu,
                &comp.name,
                debug_logging,
                CoSimulationMode::default(),
            )?),
            Interface::ModelExchange => Unit::ModelExchange(Exchange::new(
                &comp.fmu,
                &comp.name,
                debug_logging,
                comp.fmu
                    .default_tolerance
                    .unwrap_or(MODEL_EXCHANGE_TOLERANCE),
            )?),
        })
    }
}

/// One instantiated component with the value references of its input and output connectors.
pub(crate) struct Run {
    unit: Unit,
    io: RunIo,
}

/// A component's connector value references: Real inputs (held over a step), the other
/// inputs (set in event mode for Model Exchange), outputs.
struct RunIo {
    real_in: Io,
    discrete_in: Io,
    out: Io,
}

/// Value references with the global connector index (into the connector values) of each
/// value in their buffer.
struct Io {
    refs: Refs,
    slots: Vec<usize>,
}

impl Io {
    fn new(comp: &Component, base: usize, kind: ConnectorKind, pick: fn(VarType) -> bool) -> Io {
        let chosen: Vec<(usize, &Variable)> = comp
            .connectors
            .iter()
            .enumerate()
            .filter(|(_, k)| k.kind == kind && pick(k.ty))
            .map(|(ki, k)| (base + ki, &comp.fmu.variables[k.variable]))
            .collect();
        let refs = Refs::new(chosen.iter().map(|(_, v)| *v));
        // The buffer holds the values batch by batch (one batch per wire type, in order of
        // first appearance): the slots in that order. Connectors are scalars (checked when
        // the system is opened).
        let mut slots = Vec::with_capacity(chosen.len());
        for b in &refs.batches {
            slots.extend(
                chosen
                    .iter()
                    .filter(|(_, v)| v.wire() == b.wire)
                    .map(|(slot, _)| *slot),
            );
        }
        Io { refs, slots }
    }

    #[inline]
    fn set<const TIMED: bool>(
        &mut self,
        instance: &mut (impl Common + ?Sized),
        values: &[f64],
        fmu_time: &mut Duration,
    ) -> Result<(), CallError> {
        if !self.refs.is_empty() {
            for (b, &s) in self.refs.values.iter_mut().zip(&self.slots) {
                *b = values[s];
            }
            let refs = &self.refs;
            timed::<TIMED, _>(fmu_time, || refs.set(instance))?;
        }
        Ok(())
    }

    #[inline]
    fn get<const TIMED: bool>(
        &mut self,
        instance: &mut (impl Common + ?Sized),
        values: &mut [f64],
        fmu_time: &mut Duration,
    ) -> Result<(), CallError> {
        if !self.refs.is_empty() {
            let refs = &mut self.refs;
            timed::<TIMED, _>(fmu_time, || refs.get(instance))?;
            for (b, &s) in self.refs.values.iter().zip(&self.slots) {
                values[s] = *b;
            }
        }
        Ok(())
    }
}

#[inline(always)]
fn timed<const TIMED: bool, R>(acc: &mut Duration, f: impl FnOnce() -> R) -> R {
    if TIMED {
        let t0 = Instant::now();
        let r = f();
        *acc += t0.elapsed();
        r
    } else {
        f()
    }
}

impl Run {
    /// The instance, for the next run of a session.
    pub(crate) fn into_unit(self) -> Unit {
        self.unit
    }

    pub(crate) fn new(comp: &Component, unit: Unit, base: usize) -> Run {
        use ConnectorKind::{Input, Output};
        Run {
            unit,
            io: RunIo {
                real_in: Io::new(comp, base, Input, |t| t == VarType::Real),
                discrete_in: Io::new(comp, base, Input, |t| t != VarType::Real),
                out: Io::new(comp, base, Output, |_| true),
            },
        }
    }

    /// As fmpy: no tolerance and no stop time in the experiment; `parameters` (index into
    /// the FMU's variables, value; set in order, so a later one wins) are the start values.
    /// A Model Exchange component then iterates its first event and enters continuous-time
    /// mode.
    pub(crate) fn initialize(
        &mut self,
        comp: &Component,
        start: f64,
        parameters: &[(usize, crate::value::Value)],
    ) -> Result<(), RunError> {
        let variables = &comp.fmu.variables;
        let instance = self.unit.common();
        unit::enter_initialization(instance, variables, None, start, None, parameters)?;
        instance.exit_initialization_mode()?;
        if let Unit::ModelExchange(exchange) = &mut self.unit {
            exchange.start()?;
        }
        Ok(())
    }

    /// The connector inputs, then one communication step `[time, time + h]`: the FMU's step,
    /// or the master's integration through the events on the way (discrete inputs set in
    /// event mode, continuous ones held over the step).
    #[inline]
    fn step<const TIMED: bool>(
        &mut self,
        values: &mut [f64],
        time: f64,
        h: f64,
        fmu_time: &mut Duration,
    ) -> Result<(), RunError> {
        let io = &mut self.io;
        match &mut self.unit {
            Unit::CoSimulation(instance) => {
                io.real_in.set::<TIMED>(&mut **instance, values, fmu_time)?;
                io.discrete_in
                    .set::<TIMED>(&mut **instance, values, fmu_time)?;
                let end = timed::<TIMED, _>(fmu_time, || instance.do_step(time, h))?;
                if end.early_return.is_some() {
                    // Instantiated without earlyReturnAllowed: a standard violation.
                    return Err(RunError::Call((
                        "fmi3DoStep (returned early uninvited)",
                        Status::Error,
                    )));
                }
                io.out.get::<TIMED>(&mut **instance, values, fmu_time)?;
            }
            Unit::ModelExchange(exchange) => {
                io.real_in
                    .set::<TIMED>(&mut *exchange.instance, values, fmu_time)?;
                if !io.discrete_in.refs.is_empty() {
                    let mut elapsed = Duration::ZERO;
                    let discrete = &mut io.discrete_in;
                    exchange.handle_event(&mut |instance: &mut dyn ModelExchange| {
                        discrete.set::<TIMED>(instance, values, &mut elapsed)
                    })?;
                    *fmu_time += elapsed;
                }
                timed::<TIMED, _>(fmu_time, || exchange.advance(time, time + h))?;
                io.out
                    .get::<TIMED>(&mut *exchange.instance, values, fmu_time)?;
            }
        }
        Ok(())
    }

    /// The output connectors' values into `values`.
    #[inline]
    pub(crate) fn read_outputs<const TIMED: bool>(
        &mut self,
        values: &mut [f64],
        fmu_time: &mut Duration,
    ) -> Result<(), CallError> {
        self.io
            .out
            .get::<TIMED>(self.unit.common(), values, fmu_time)
    }

    /// The error of a failed call or integration at `time`, carrying the rows so far.
    pub(crate) fn fail(
        &mut self,
        name: &str,
        failed: RunError,
        time: f64,
        result: SimulationResult,
    ) -> MasterError {
        match failed {
            RunError::Call(call) => unit::fail(self.unit.common(), call, time, result),
            RunError::Integrate(e) => MasterError::Integrator {
                component: name.to_string(),
                time,
                message: e.to_string(),
                partial: Some(Box::new(result)),
            },
        }
    }

    fn terminate(&mut self, time: f64, result: &SimulationResult) -> Result<(), MasterError> {
        unit::terminate(self.unit.common(), time, result)
    }
}
