//! What a sensor suite measures: channels, each of one kind (a position, an angle, a
//! velocity, an angular rate), named as the plant output it reads.
//!
//! What must hold: a channel's kind comes from its role in the vehicle's model (the tracked
//! point's coordinates and their rates, the other configuration coordinates and theirs), as
//! the trackers' measurement noise classifies the states (`fmu-controller/src/noise.rs`,
//! whose kinds these are), so one `sigma_position` means the same deviation to both.

/// The kinds of measured quantities, each with its own noise parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Positions (m).
    Position,
    /// Angles (rad).
    Angle,
    /// Velocities (m/s).
    Velocity,
    /// Angular rates (rad/s).
    Rate,
}

impl Kind {
    pub const ALL: [Kind; 4] = [Kind::Position, Kind::Angle, Kind::Velocity, Kind::Rate];

    /// The word of the parameters of this kind: `sigma_position`, `bias_position`,
    /// `measure_position`, ...
    pub fn word(self) -> &'static str {
        match self {
            Kind::Position => "position",
            Kind::Angle => "angle",
            Kind::Velocity => "velocity",
            Kind::Rate => "rate",
        }
    }

    /// The SI unit of a measurement of this kind.
    pub fn unit(self) -> &'static str {
        match self {
            Kind::Position => "m",
            Kind::Angle => "rad",
            Kind::Velocity => "m/s",
            Kind::Rate => "rad/s",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// One value per [`Kind`], in the order of [`Kind::ALL`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerKind<T>(pub [T; 4]);

impl<T: Copy> PerKind<T> {
    pub fn get(&self, kind: Kind) -> T {
        self.0[kind.index()]
    }

    pub fn get_mut(&mut self, kind: Kind) -> &mut T {
        &mut self.0[kind.index()]
    }
}

/// One measured quantity: the plant output it reads and its kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    pub name: &'static str,
    pub kind: Kind,
}

impl Channel {
    pub const fn new(name: &'static str, kind: Kind) -> Self {
        Self { name, kind }
    }
}
