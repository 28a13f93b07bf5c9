//! Measurement locations and axes, their weightings and the multiplying factors `k` of
//! ISO 2631-1 (7.2.3 for health, 8.2.3 / Table 1 for comfort), and the vibration total value
//! `a_v = sqrt(Σ k_i² a_wi²)` (ISO 2631-1 eq. (9)).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::{ComfortError, Weighting};

/// Where a channel was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Location {
    /// Seat surface, seated person.
    Seat,
    /// Seat back, seated person.
    Backrest,
    /// Feet of a seated person.
    Feet,
    /// Floor under a standing person: the standing person's total, apart
    /// from the seated person's (ISO 2631-1 8.2). Also taken as a seat's
    /// base by SEAT where no `seat_base` channel is mapped.
    Floor,
    /// The base of a seat (its mounting on the floor, ISO 10326-1's
    /// platform): the seat's input for SEAT and its transmissibility, in no
    /// person's total (no k factor).
    #[serde(rename = "seat_base")]
    SeatBase,
}

/// The posture a location's vibration enters the total of (ISO 2631-1 8.2):
/// totals combine only the locations of one posture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Posture {
    /// Seat surface, backrest and feet of a seated person.
    Seated,
    /// The floor under a standing person.
    Standing,
}

impl Location {
    /// The posture whose total this location enters (None: the seat's base,
    /// which is no person's).
    pub fn posture(self) -> Option<Posture> {
        match self {
            Location::Seat | Location::Backrest | Location::Feet => Some(Posture::Seated),
            Location::Floor => Some(Posture::Standing),
            Location::SeatBase => None,
        }
    }
}

/// Axis of a channel (basicentric, ISO 2631-1 Figure 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Fore-aft translation, m/s².
    X,
    /// Lateral translation, m/s².
    Y,
    /// Vertical translation, m/s².
    Z,
    /// Roll, rad/s².
    Rx,
    /// Pitch, rad/s².
    Ry,
    /// Yaw, rad/s².
    Rz,
}

impl Axis {
    /// Whether the axis is rotational (rad/s²).
    pub fn is_rotational(self) -> bool {
        matches!(self, Axis::Rx | Axis::Ry | Axis::Rz)
    }
}

/// What a total value is formed for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Purpose {
    /// Health (ISO 2631-1 7.2.3): seat only, x, y: 1.4, z: 1.
    Health,
    /// Comfort (ISO 2631-1 8.2.3).
    Comfort,
}

/// A channel's location and axis, written `location:axis` (e.g. `seat:z`, `backrest:x`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ChannelPlace {
    /// Location.
    pub location: Location,
    /// Axis.
    pub axis: Axis,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Location::Seat => "seat",
            Location::Backrest => "backrest",
            Location::Feet => "feet",
            Location::Floor => "floor",
            Location::SeatBase => "seat_base",
        })
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Rx => "rx",
            Axis::Ry => "ry",
            Axis::Rz => "rz",
        })
    }
}

impl fmt::Display for Purpose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Purpose::Health => "health",
            Purpose::Comfort => "comfort",
        })
    }
}

impl FromStr for Location {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "seat" => Ok(Location::Seat),
            "backrest" | "back" => Ok(Location::Backrest),
            "feet" => Ok(Location::Feet),
            "floor" => Ok(Location::Floor),
            "seat_base" | "seat-base" | "base" => Ok(Location::SeatBase),
            _ => Err(ComfortError::UnknownLocation(s.to_string())),
        }
    }
}

impl FromStr for Axis {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            "rx" => Ok(Axis::Rx),
            "ry" => Ok(Axis::Ry),
            "rz" => Ok(Axis::Rz),
            _ => Err(ComfortError::UnknownAxis(s.to_string())),
        }
    }
}

impl FromStr for ChannelPlace {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (loc, axis) = s.split_once(':').ok_or_else(|| ComfortError::BadOption {
            option: "channel",
            reason: format!("`{s}` is not LOCATION:AXIS (e.g. seat:z)"),
        })?;
        Ok(ChannelPlace { location: loc.parse()?, axis: axis.parse()? })
    }
}

impl fmt::Display for ChannelPlace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.location, self.axis)
    }
}

impl ChannelPlace {
    /// The weighting ISO 2631-1 Tables 1 and 2 assign: seat x, y: Wd, z: Wk, rotations: We;
    /// backrest x: Wc, y, z: Wd; feet x, y, z: Wk; floor (standing) x, y: Wd, z: Wk; the
    /// seat's base as the seat (x, y: Wd, z: Wk), so that SEAT compares like with like.
    pub fn default_weighting(self) -> Result<Weighting, ComfortError> {
        use Axis::*;
        use Location::*;
        match (self.location, self.axis) {
            (Seat, X | Y) => Ok(Weighting::Wd),
            (Seat, Z) => Ok(Weighting::Wk),
            (Seat, Rx | Ry | Rz) => Ok(Weighting::We),
            (Backrest, X) => Ok(Weighting::Wc),
            (Backrest, Y | Z) => Ok(Weighting::Wd),
            (Feet, X | Y | Z) => Ok(Weighting::Wk),
            (Floor, X | Y) => Ok(Weighting::Wd),
            (Floor, Z) => Ok(Weighting::Wk),
            (SeatBase, X | Y) => Ok(Weighting::Wd),
            (SeatBase, Z) => Ok(Weighting::Wk),
            _ => Err(self.no_factor("weighting")),
        }
    }

    /// The multiplying factor `k` (dimensionless; for rotations in m/rad).
    ///
    /// Health (7.2.3): seat x, y: 1.4; seat z: 1.0; nothing else. Comfort (8.2.3): seat x, y,
    /// z: 1.0, rx: 0.63, ry: 0.4, rz: 0.2; backrest x: 0.8, y: 0.5, z: 0.4; feet x, y: 0.25,
    /// z: 0.4; floor x, y, z: 1.0 (the standing person's total); the seat's base: none.
    pub fn k_factor(self, purpose: Purpose) -> Result<f64, ComfortError> {
        use Axis::*;
        use Location::*;
        let k = match (purpose, self.location, self.axis) {
            (Purpose::Health, Seat, X | Y) => 1.4,
            (Purpose::Health, Seat, Z) => 1.0,
            (Purpose::Comfort, Seat, X | Y | Z) => 1.0,
            (Purpose::Comfort, Seat, Rx) => 0.63,
            (Purpose::Comfort, Seat, Ry) => 0.4,
            (Purpose::Comfort, Seat, Rz) => 0.2,
            (Purpose::Comfort, Backrest, X) => 0.8,
            (Purpose::Comfort, Backrest, Y) => 0.5,
            (Purpose::Comfort, Backrest, Z) => 0.4,
            (Purpose::Comfort, Feet, X | Y) => 0.25,
            (Purpose::Comfort, Feet, Z) => 0.4,
            (Purpose::Comfort, Floor, X | Y | Z) => 1.0,
            _ => return Err(self.no_factor(&purpose.to_string())),
        };
        Ok(k)
    }

    fn no_factor(self, purpose: &str) -> ComfortError {
        ComfortError::NoFactor {
            purpose: purpose.to_string(),
            location: self.location.to_string(),
            axis: self.axis.to_string(),
        }
    }
}

/// Vibration total value `sqrt(Σ (k_i a_i)²)` of `(k, a_w)` pairs, in the unit of `a_w`.
pub fn vibration_total_value(terms: &[(f64, f64)]) -> f64 {
    terms.iter().map(|(k, a)| (k * a) * (k * a)).sum::<f64>().sqrt()
}
