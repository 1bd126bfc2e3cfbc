//! What the filter knows of a vehicle: its dynamic state in both cable modes, the external
//! forces and the mass error that act on it, what its sensors measure, and how its mode
//! switches; for the quadrotor with a load ([`Params`], over the link coordinates of
//! `quadload_physics::link_coordinates`) and the plain quadrotor ([`QuadrotorParams`]).
//!
//! What must hold: the equations are the physics core's (`link_coordinates::derivative_generic`,
//! `Vehicle::derivative`, the jerk of `link_coordinates::retauten_generic`, the switching
//! rule of `quadload_physics::contact`), over any number type, so the filter's Jacobians are
//! exact (dual numbers) and nothing here writes an equation of motion again. A mass error
//! `dm` at the tracked point (the load; the plain quadrotor itself) acts as the force
//! `-dm (a + g e_z)` there, `a` the point's acceleration under the other forces: a heavier
//! load's weight and inertia, to first order in `dm` (as the trackers' offset-free observer
//! models it).

use num_dual::DualNum;
use quadload_physics::contact;
use quadload_physics::hybrid::Mode;
use quadload_physics::link_coordinates::{self as link, lidx};
use quadload_physics::quadrotor::{idx as qidx, QuadrotorParams};
use quadload_physics::taut::{idx, Forces, FORCE_NAMES};
use quadload_physics::{Params, Vehicle};

use crate::channels::{Channel, Kind};

/// A vehicle as the filter sees it. `s` is the dynamic state ([`ProcessModel::states`]),
/// `u` the inputs held over a sample, `forces` the external forces
/// ([`ProcessModel::forces`]), `mass_error` the tracked point's mass error (kg).
pub trait ProcessModel: Clone + Send + Sync + 'static {
    /// The dynamic states' names; the first [`ProcessModel::ESTIMATED`] are the vehicle's
    /// state as the trackers take it (the estimate the filter outputs).
    fn states(&self) -> &'static [&'static str];
    /// How many of the first states are the vehicle's state the trackers take.
    const ESTIMATED: usize;
    /// The external forces' names (plant inputs where the plant has them).
    fn forces(&self) -> &'static [&'static str];
    /// What the sensors measure, in the sensor's channel order.
    fn channels(&self) -> &'static [Channel];
    /// The number of inputs (rotor thrusts).
    fn inputs(&self) -> usize;
    /// The kind of each dynamic state (its prior's scale before the first measurement);
    /// `None` for a state fixed in the starting mode (a taut cable's `r`, `dr`).
    fn state_kind(&self, i: usize) -> Option<Kind>;
    /// The states an unmodelled acceleration drives in `mode`, with the acceleration's
    /// kind (translational: [`Kind::Velocity`], angular: [`Kind::Rate`]).
    fn driven(&self, mode: Mode) -> &'static [(usize, Kind)];
    /// `ds/dt` in `mode`, over any number type.
    fn derivative<D: DualNum<Primitive = f64> + Copy>(
        &self,
        mode: Mode,
        s: &[D],
        u: &[f64],
        forces: &[D],
        mass_error: D,
        out: &mut [D],
    );
    /// The channels' true values at `s` (one per [`ProcessModel::channels`]).
    fn measure<D: DualNum<Primitive = f64> + Copy>(&self, s: &[D], out: &mut [D]);
    /// The indicator of `mode`'s end: the mode switches where it is at or below zero. By
    /// default a vehicle of one mode, which never switches.
    fn indicator(&self, _mode: Mode, _s: &[f64], _u: &[f64], _forces: &[f64]) -> f64 {
        1.0
    }
    /// The jump at a switch from `mode` (over any number type) into `out`; the new mode. By
    /// default none.
    fn switch<D: DualNum<Primitive = f64> + Copy>(
        &self,
        mode: Mode,
        s: &[D],
        _u: &[f64],
        _forces: &[f64],
        out: &mut [D],
    ) -> Mode {
        out.copy_from_slice(s);
        mode
    }
    /// A first guess of the dynamic state from a reading's channels (`usable[c]`: channel
    /// `c` measured): the measured states, zero for the others, in the starting mode.
    fn guess(&self, z: &[f64], usable: &[bool]) -> Vec<f64>;
}

/// The load vehicle's channels: its eight states, then the quadrotor's position and
/// velocity (the plant's outputs of those names).
pub const LOAD_CHANNELS: [Channel; 12] = [
    Channel::new("y_L", Kind::Position),
    Channel::new("z_L", Kind::Position),
    Channel::new("phi_L", Kind::Angle),
    Channel::new("phi_Q", Kind::Angle),
    Channel::new("dy_L", Kind::Velocity),
    Channel::new("dz_L", Kind::Velocity),
    Channel::new("dphi_L", Kind::Rate),
    Channel::new("dphi_Q", Kind::Rate),
    Channel::new("y_Q", Kind::Position),
    Channel::new("z_Q", Kind::Position),
    Channel::new("dy_Q", Kind::Velocity),
    Channel::new("dz_Q", Kind::Velocity),
];

/// The plain quadrotor's channels: its six states.
pub const QUADROTOR_CHANNELS: [Channel; 6] = [
    Channel::new("y", Kind::Position),
    Channel::new("z", Kind::Position),
    Channel::new("phi", Kind::Angle),
    Channel::new("dy", Kind::Velocity),
    Channel::new("dz", Kind::Velocity),
    Channel::new("dphi", Kind::Rate),
];

/// The plain quadrotor's external force (on its centre, world frame).
pub const QUADROTOR_FORCE_NAMES: [&str; 2] = ["F_y", "F_z"];

const LOAD_TAUT_DRIVEN: [(usize, Kind); 4] = [
    (idx::DY_L, Kind::Velocity),
    (idx::DZ_L, Kind::Velocity),
    (idx::DPHI_L, Kind::Rate),
    (idx::DPHI_Q, Kind::Rate),
];
const LOAD_SLACK_DRIVEN: [(usize, Kind); 5] = [
    (idx::DY_L, Kind::Velocity),
    (idx::DZ_L, Kind::Velocity),
    (idx::DPHI_L, Kind::Rate),
    (idx::DPHI_Q, Kind::Rate),
    (lidx::DR, Kind::Velocity),
];

fn array<D: Copy, const N: usize>(s: &[D]) -> [D; N] {
    std::array::from_fn(|i| s[i])
}

impl ProcessModel for Params {
    const ESTIMATED: usize = 8;

    fn states(&self) -> &'static [&'static str] {
        &link::STATE_NAMES
    }

    fn forces(&self) -> &'static [&'static str] {
        &FORCE_NAMES
    }

    fn channels(&self) -> &'static [Channel] {
        &LOAD_CHANNELS
    }

    fn inputs(&self) -> usize {
        2
    }

    fn state_kind(&self, i: usize) -> Option<Kind> {
        match i {
            idx::Y_L | idx::Z_L => Some(Kind::Position),
            idx::PHI_L | idx::PHI_Q => Some(Kind::Angle),
            idx::DY_L | idx::DZ_L => Some(Kind::Velocity),
            idx::DPHI_L | idx::DPHI_Q => Some(Kind::Rate),
            _ => None,
        }
    }

    fn driven(&self, mode: Mode) -> &'static [(usize, Kind)] {
        match mode {
            Mode::Taut => &LOAD_TAUT_DRIVEN,
            Mode::Slack => &LOAD_SLACK_DRIVEN,
        }
    }

    fn derivative<D: DualNum<Primitive = f64> + Copy>(
        &self,
        mode: Mode,
        s: &[D],
        u: &[f64],
        forces: &[D],
        mass_error: D,
        out: &mut [D],
    ) {
        let w: [D; 10] = array(s);
        let u = [D::from(u[0]), D::from(u[1])];
        let f: [D; 4] = array(forces);
        let free = link::derivative_generic(self, mode, &w, &u, &f);
        let loaded = [
            f[0] - mass_error * free[idx::DY_L],
            f[1] - mass_error * (free[idx::DZ_L] + self.g),
            f[2],
            f[3],
        ];
        out.copy_from_slice(&link::derivative_generic(self, mode, &w, &u, &loaded));
    }

    fn measure<D: DualNum<Primitive = f64> + Copy>(&self, s: &[D], out: &mut [D]) {
        let w: [D; 10] = array(s);
        out[..8].copy_from_slice(&s[..8]);
        out[8..12].copy_from_slice(&link::quadrotor_generic(&w));
    }

    fn indicator(&self, mode: Mode, s: &[f64], u: &[f64], forces: &[f64]) -> f64 {
        let w = link::LinkState::from_column_slice(s);
        let z = link::event_indicators(
            self,
            mode,
            &w,
            &[u[0], u[1]].into(),
            &Forces::from_column_slice(forces),
        );
        match mode {
            Mode::Taut => z[0],
            Mode::Slack => z[1],
        }
    }

    fn switch<D: DualNum<Primitive = f64> + Copy>(
        &self,
        mode: Mode,
        s: &[D],
        u: &[f64],
        forces: &[f64],
        out: &mut [D],
    ) -> Mode {
        match mode {
            // Continuous: a taut cable has r = l and dr = 0, where the slack flight starts.
            Mode::Taut => {
                out.copy_from_slice(s);
                Mode::Slack
            }
            Mode::Slack => {
                let (after, _) = link::retauten_generic(self, &array::<D, 10>(s));
                out.copy_from_slice(&after);
                let x = quadload_physics::State::from_fn(|i, _| after[i].re());
                if contact::holds_taut(
                    self,
                    &x,
                    &[u[0], u[1]].into(),
                    &Forces::from_column_slice(forces),
                ) {
                    Mode::Taut
                } else {
                    Mode::Slack
                }
            }
        }
    }

    fn guess(&self, z: &[f64], usable: &[bool]) -> Vec<f64> {
        let mut s = vec![0.0; 10];
        for i in 0..8 {
            if usable[i] {
                s[i] = z[i];
            }
        }
        s[lidx::R] = self.l;
        s
    }
}

/// The plain quadrotor never switches: it flies in [`Mode::Taut`], which here means no
/// more than "its one mode".
impl ProcessModel for QuadrotorParams {
    const ESTIMATED: usize = 6;

    fn states(&self) -> &'static [&'static str] {
        &<QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES
    }

    fn forces(&self) -> &'static [&'static str] {
        &QUADROTOR_FORCE_NAMES
    }

    fn channels(&self) -> &'static [Channel] {
        &QUADROTOR_CHANNELS
    }

    fn inputs(&self) -> usize {
        2
    }

    fn state_kind(&self, i: usize) -> Option<Kind> {
        Some(QUADROTOR_CHANNELS[i].kind)
    }

    fn driven(&self, _mode: Mode) -> &'static [(usize, Kind)] {
        &[
            (qidx::DY, Kind::Velocity),
            (qidx::DZ, Kind::Velocity),
            (qidx::DPHI, Kind::Rate),
        ]
    }

    fn derivative<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _mode: Mode,
        s: &[D],
        u: &[f64],
        forces: &[D],
        mass_error: D,
        out: &mut [D],
    ) {
        let x: [D; 6] = array(s);
        let u = [D::from(u[0]), D::from(u[1])];
        let mut dx = <QuadrotorParams as Vehicle<6, 2>>::derivative(self, &x, &u);
        // The force on the centre accelerates it by F / m_Q, the mass error's part at the
        // acceleration under the thrust and the other force.
        let (ay, az) = (
            dx[qidx::DY] + forces[0] / self.m_q,
            dx[qidx::DZ] + forces[1] / self.m_q,
        );
        dx[qidx::DY] += (forces[0] - mass_error * ay) / self.m_q;
        dx[qidx::DZ] += (forces[1] - mass_error * (az + self.g)) / self.m_q;
        out.copy_from_slice(&dx);
    }

    fn measure<D: DualNum<Primitive = f64> + Copy>(&self, s: &[D], out: &mut [D]) {
        out.copy_from_slice(&s[..6]);
    }

    fn guess(&self, z: &[f64], usable: &[bool]) -> Vec<f64> {
        (0..6).map(|i| if usable[i] { z[i] } else { 0.0 }).collect()
    }
}
