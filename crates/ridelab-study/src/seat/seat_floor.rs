//! The floor under the seat, as a response of a vehicle run: the point of
//! the body where the seat's spring sits (the seat connection's lower end),
//! its vertical acceleration, Wk-weighted (ISO 2631-1, as the seat's own
//! response), and beside it the in-vehicle SEAT, `a_w(seat) / a_w(floor)`.
//!
//! # Which connection is the seat
//! The vehicle's only `suspension_seat` connection, else its only
//! connection whose name has `seat` (as `seat-test` finds it,
//! [`crate::seat_test::seat_under_test`]). Its lower end must be a point of
//! a body with a heave DOF. The seat's response is the vehicle's
//! Wk-weighted acceleration response of the heave DOF of the body at the
//! seat's upper end. A vehicle without such a seat gets no `seat_floor`.
//!
//! # The floor's samples
//! The point's vertical acceleration is the connection's lower-end row
//! (heave plus the pitch and roll terms of the point, as the seat's force
//! law sees it) applied to the DOF accelerations of each sample, and
//! evaluated by the same online statistics as every response
//! ([`crate::stream::StreamingEvaluation`]): a weighted r.m.s. over the same
//! window by the same weighting.
//!
//! # What it tells the seat's designer
//! - `seat_natural_frequency_hz`: `sqrt(k/m)/(2 pi)` of the seat's static
//!   stiffness `k` at the static equilibrium (the connection's quasi-static
//!   stiffness) and the mass `m` of the body above it (the payload);
//! - `isolation_frequency_hz`: `sqrt(2)` times it, above which a linear
//!   seat attenuates and more damping or friction transmits more;
//! - `floor_weighted_energy_above_isolation_fraction`: the share of the
//!   floor's Wk-weighted mean square above it, from the floor's Welch PSD
//!   times `|W_k|^2`;
//! - `floor_modes_hz`: the vehicle's modes (tangent modal analysis at the
//!   static equilibrium, [`ridelab_model::modal`]) whose dominant DOF
//!   among those of the bodies other than the seat's (the largest entry of
//!   the normalised shape) is one of the floor body's: the modes in which
//!   the floor moves most, the seat's own motion left aside (a seat tuned
//!   near a floor mode dominates that mode's shape), and whose largest
//!   kinetic-energy share is not the seat body's (not the seat's own mode).
//!
//! [`seat_floor_warnings`] turns these into warnings.

use crate::response::{EvaluationError, EvaluationSettings, ResponseReport};
use crate::stream::StreamingEvaluation;
use ridelab_comfort::Weighting;
use ridelab_model::assembly::{End, Row};
use ridelab_model::elements::Element;
use ridelab_model::vehicle::{Quantity, ResponseDef, VehicleFile};
use ridelab_model::{Assembly, Inputs, RunConfig, RunError, SampleSink};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The name of the floor's response in reports.
pub const SEAT_FLOOR_RESPONSE: &str = "seat_floor";

/// Within this relative distance of a floor mode, the seat's natural
/// frequency is warned of (20 %).
pub const MODE_PROXIMITY: f64 = 0.2;

/// Above this share of the floor's weighted energy above `sqrt(2) f_n`,
/// the isolation region is warned of (most of it: one half).
pub const ISOLATION_SHARE: f64 = 0.5;

/// What `seat_floor` holds (`seat_floor.note`).
pub const SEAT_FLOOR_NOTE: &str = "floor = the vertical acceleration (m/s^2) of the point of `body` at (x_m, y_m) where the seat connection's lower end sits, evaluated as the seat's response (Wk); seat_factor = seat_aw_m_per_s2 / floor_aw_m_per_s2, the in-vehicle SEAT; seat_natural_frequency_hz = sqrt(k/m)/(2 pi) of the seat's static stiffness k (N/m) at the static equilibrium and the payload m (kg) above it on a rigid floor; floor_weighted_energy_above_isolation_fraction = share of the floor's Wk-weighted mean square above isolation_frequency_hz = sqrt(2) f_n (Welch PSD times |Wk|^2); weighted_energy_bands = the floor's and the seat's shares of their Wk-weighted mean square per band [low, high) Hz (Welch PSD times |Wk|^2); floor_modes_hz = modes whose dominant DOF (largest normalised shape entry) outside the seat's body is one of `body`'s and whose largest kinetic-energy share is not the seat body's";

/// Where the seat sits in a vehicle: its connection and the floor point.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatFloorPoint {
    /// The seat's connection.
    pub connection: String,
    /// Its index in the assembly's connections.
    pub connection_index: usize,
    /// The body under the seat (the lower end's body).
    pub body: String,
    /// The lower end's longitudinal position from the body's CG, m.
    pub x_m: f64,
    /// The lower end's lateral position from the body's CG, m (+y left).
    pub y_m: f64,
    /// The heave DOF of the floor's body.
    pub dof: String,
    /// The lower end's row over the DOFs.
    pub row: Row,
    /// The Wk-weighted response of the seat's body (None: the vehicle has none).
    pub seat_response: Option<String>,
    /// Mass of the body above the seat, kg.
    pub payload_kg: f64,
    /// The body above the seat.
    pub seat_body: String,
}

impl SeatFloorPoint {
    /// The seat of `vehicle` compiled as `asm` (None: the vehicle has no
    /// seat whose lower end is a body point with a heave DOF).
    pub fn find(vehicle: &VehicleFile, asm: &Assembly) -> Option<Self> {
        let seats: Vec<usize> = (0..asm.connections.len())
            .filter(|&i| matches!(asm.connections[i].element, Element::SuspensionSeat(_)))
            .collect();
        let named: Vec<usize> =
            (0..asm.connections.len()).filter(|&i| asm.connections[i].name.contains("seat")).collect();
        let ci = match (seats.as_slice(), named.as_slice()) {
            ([one], _) | ([], [one]) => *one,
            _ => return None,
        };
        let c = &asm.connections[ci];
        let End::Body(row) = c.lower else { return None };
        let def = vehicle.connections.iter().find(|d| d.name == c.name)?;
        if def.lower.rotation.is_some() || def.upper.rotation.is_some() {
            return None;
        }
        let body_of = |name: &str| vehicle.bodies.iter().find(|b| b.name == name);
        let floor = body_of(def.lower.body.as_deref()?)?;
        let dof = floor.dofs.z.clone()?;
        let upper = body_of(def.upper.body.as_deref()?)?;
        let seat_dof = upper.dofs.z.as_deref();
        let seat_response = vehicle
            .responses
            .iter()
            .find(|r| {
                Some(r.dof.as_str()) == seat_dof
                    && r.quantity == Quantity::Acceleration
                    && r.weighting.as_deref().is_some_and(|w| w.eq_ignore_ascii_case("wk"))
            })
            .map(|r| r.name.clone());
        Some(Self {
            connection: c.name.clone(),
            connection_index: ci,
            body: floor.name.clone(),
            x_m: def.lower.x_m.unwrap_or(0.0),
            y_m: def.lower.y_m.unwrap_or(0.0),
            dof,
            row,
            seat_response,
            payload_kg: upper.mass_kg,
            seat_body: upper.name.clone(),
        })
    }

    /// The floor's response definition (its DOF names the floor's body heave
    /// for the unit; the samples are the point's).
    fn response_def(&self) -> ResponseDef {
        ResponseDef {
            name: SEAT_FLOOR_RESPONSE.into(),
            dof: self.dof.clone(),
            quantity: Quantity::Acceleration,
            weighting: Some("Wk".into()),
        }
    }
}

/// The online statistics of the floor point's acceleration, a [`SampleSink`].
pub struct SeatFloorMeter {
    eval: StreamingEvaluation,
    row: Row,
    n: usize,
    failure: Option<EvaluationError>,
}

impl std::fmt::Debug for SeatFloorMeter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SeatFloorMeter").field("eval", &self.eval).finish()
    }
}

impl SeatFloorMeter {
    /// A meter for a run of `config` of `asm` with statistics from `settle_s`
    /// (s), evaluated with `settings` (as the run's responses).
    pub fn new(
        point: &SeatFloorPoint,
        asm: &Assembly,
        config: &RunConfig,
        settle_s: f64,
        settings: &EvaluationSettings,
    ) -> Result<Self, EvaluationError> {
        let eval = StreamingEvaluation::new(asm, &[point.response_def()], config, settle_s, settings, None)?;
        Ok(Self { eval, row: point.row, n: asm.n_dof(), failure: None })
    }

    /// The floor's statistics and evaluation.
    pub fn finish(mut self) -> Result<ResponseReport, EvaluationError> {
        if let Some(e) = self.failure.take() {
            return Err(e);
        }
        let (mut map, _, _) = self.eval.finish()?;
        let mut r = map.remove(SEAT_FLOOR_RESPONSE).expect("the meter's one response");
        r.summary.dof = "point".into();
        Ok(r)
    }
}

impl SampleSink for SeatFloorMeter {
    fn push(&mut self, t_s: f64, _y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        let a = self.row.dot(&dy[self.n..2 * self.n]);
        if let Err(e) = self.eval.push_values(t_s, |_, _| a) {
            let reason = e.to_string();
            self.failure = Some(e);
            return Err(RunError::Sink { reason });
        }
        Ok(())
    }
}

/// The `seat_floor` block of a run: the floor under the seat and the
/// in-vehicle SEAT.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeatFloorReport {
    /// The seat's connection.
    pub connection: String,
    /// The body under the seat.
    pub body: String,
    /// The floor point's longitudinal position from the body's CG, m.
    pub x_m: f64,
    /// The floor point's lateral position from the body's CG, m (+y left).
    pub y_m: f64,
    /// The floor's vertical acceleration: statistics and Wk evaluation (unit m/s^2).
    pub floor: ResponseReport,
    /// The floor's Wk-weighted r.m.s. acceleration, m/s^2.
    pub floor_aw_m_per_s2: Option<f64>,
    /// The seat's response (None: the vehicle has no Wk response of the seat's body).
    pub seat_response: Option<String>,
    /// Its Wk-weighted r.m.s. acceleration, m/s^2.
    pub seat_aw_m_per_s2: Option<f64>,
    /// The in-vehicle SEAT, `seat_aw / floor_aw`, dimensionless.
    pub seat_factor: Option<f64>,
    /// Mass above the seat, kg.
    pub payload_kg: f64,
    /// The seat's static stiffness at the static equilibrium, N/m.
    pub seat_stiffness_n_per_m: Option<f64>,
    /// `sqrt(k/m)/(2 pi)` with the payload, Hz.
    pub seat_natural_frequency_hz: Option<f64>,
    /// `sqrt(2)` times it, Hz.
    pub isolation_frequency_hz: Option<f64>,
    /// Share of the floor's Wk-weighted mean square above `isolation_frequency_hz`, 0..1.
    pub floor_weighted_energy_above_isolation_fraction: Option<f64>,
    /// The floor's and the seat's Wk-weighted mean square by frequency band
    /// ([`ENERGY_BANDS_HZ`]).
    pub weighted_energy_bands: Vec<BandShare>,
    /// Modes whose dominant DOF outside the seat's body is one of the floor body's, Hz.
    pub floor_modes_hz: Vec<f64>,
    /// What the numbers mean for the seat's design ([`seat_floor_warnings`]).
    pub warnings: Vec<String>,
    /// What the block holds ([`SEAT_FLOOR_NOTE`]).
    pub note: String,
}

/// The seat's static stiffness (N/m) at the static equilibrium of `asm`
/// on level ground with the loads off, and the floor body's modes (Hz)
/// from the tangent modal analysis there (empty if it fails).
fn stiffness_and_modes(asm: &Assembly, point: &SeatFloorPoint) -> (Option<f64>, Vec<f64>) {
    let inp = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
    let Ok(eq) = ridelab_model::equilibrium::static_equilibrium(asm, &inp) else {
        return (None, Vec::new());
    };
    let ci = point.connection_index;
    let k = asm
        .connection_jacobian(ci, 0.0, &eq.state, &inp)
        .static_stiffness(asm.connections[ci].element.n_states());
    let modes = ridelab_model::modal::modal_analysis_at(
        asm,
        &eq.state,
        &inp,
        ridelab_model::elements::Linearisation::Tangent,
    )
    .map(|m| {
        m.modes
            .iter()
            .filter(|md| {
                // Not the seat's own mode: the seat's body holds not the largest kinetic energy.
                let seat_mode = md
                    .kinetic_energy
                    .iter()
                    .max_by(|a, b| a.share.total_cmp(&b.share))
                    .is_some_and(|s| s.name == point.seat_body);
                !seat_mode
                    && md
                        .shape
                        .iter()
                        .filter(|e| e.body != point.seat_body)
                        .max_by(|a, b| a.re.hypot(a.im).total_cmp(&b.re.hypot(b.im)))
                        .is_some_and(|e| e.body == point.body)
            })
            .map(|md| md.frequency_hz)
            .collect()
    })
    .unwrap_or_default();
    (k.is_finite().then_some(k), modes)
}

/// The bands of `weighted_energy_bands`, Hz: below the cab modes, the cab
/// modes, between them and the drum, the drum's band (its 35 Hz eccentric
/// and harmonics on the preset), above.
pub const ENERGY_BANDS_HZ: [[f64; 2]; 5] =
    [[0.0, 4.0], [4.0, 10.0], [10.0, 25.0], [25.0, 45.0], [45.0, f64::INFINITY]];

/// One band's share of the Wk-weighted mean square.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandShare {
    /// `[low, high)`, Hz (high `null`: to the Nyquist frequency).
    pub band_hz: [Option<f64>; 2],
    /// The floor's share, 0..1.
    pub floor_share: Option<f64>,
    /// The seat's share, 0..1 (None: no seat response).
    pub seat_share: Option<f64>,
}

/// The Wk-weighted mean square of a PSD bin by bin, `G(f) |Wk(f)|^2`,
/// evaluated once for the several shares taken of it.
pub struct WeightedEnergy<'a> {
    frequency_hz: &'a [f64],
    energy: Vec<f64>,
}

impl<'a> WeightedEnergy<'a> {
    /// The bins of `psd` weighted by `|Wk|^2`.
    pub fn of(psd: &'a ridelab_signal::Psd) -> Self {
        let energy = psd
            .frequency_hz
            .iter()
            .zip(&psd.density)
            .map(|(f, g)| {
                let w = Weighting::Wk.magnitude(*f);
                g * w * w
            })
            .collect();
        Self { frequency_hz: &psd.frequency_hz, energy }
    }

    /// The share of the bins where `inside(f)` holds (None: no energy).
    fn share(&self, inside: impl Fn(f64) -> bool) -> Option<f64> {
        let (mut part, mut all) = (0.0, 0.0);
        for (f, e) in self.frequency_hz.iter().zip(&self.energy) {
            all += e;
            if inside(*f) {
                part += e;
            }
        }
        (all > 0.0).then_some(part / all)
    }

    /// Share at `lo <= f < hi` (Hz).
    pub fn share_in(&self, lo: f64, hi: f64) -> Option<f64> {
        self.share(|f| f >= lo && f < hi)
    }

    /// Share at `f > f_hz`.
    pub fn share_above(&self, f_hz: f64) -> Option<f64> {
        self.share(|f| f > f_hz)
    }
}

/// Share of the Wk-weighted mean square of `psd` at `lo <= f < hi` (Hz).
pub fn weighted_share_in(psd: &ridelab_signal::Psd, lo: f64, hi: f64) -> Option<f64> {
    WeightedEnergy::of(psd).share_in(lo, hi)
}

/// Share of the Wk-weighted mean square of `psd` at `f > f_hz`.
pub fn weighted_share_above(psd: &ridelab_signal::Psd, f_hz: f64) -> Option<f64> {
    WeightedEnergy::of(psd).share_above(f_hz)
}

/// The block of a run of `asm` whose floor evaluated to `floor` and whose
/// responses to `responses`.
pub fn seat_floor_report(
    asm: &Assembly,
    point: &SeatFloorPoint,
    floor: ResponseReport,
    responses: &BTreeMap<String, ResponseReport>,
) -> SeatFloorReport {
    let (k, floor_modes_hz) = stiffness_and_modes(asm, point);
    let f_n = k
        .filter(|k| *k > 0.0 && point.payload_kg > 0.0)
        .map(|k| (k / point.payload_kg).sqrt() / (2.0 * std::f64::consts::PI));
    let isolation = f_n.map(|f| std::f64::consts::SQRT_2 * f);
    let floor_energy = WeightedEnergy::of(&floor.psd);
    let above = isolation.and_then(|f| floor_energy.share_above(f));
    let seat_aw = point.seat_response.as_ref().and_then(|r| responses.get(r)).and_then(|r| r.weighted_rms);
    let floor_aw = floor.weighted_rms;
    let seat_factor = match (seat_aw, floor_aw) {
        (Some(s), Some(f)) if f > 0.0 => Some(s / f),
        _ => None,
    };
    let seat_energy =
        point.seat_response.as_ref().and_then(|r| responses.get(r)).map(|r| WeightedEnergy::of(&r.psd));
    let weighted_energy_bands = ENERGY_BANDS_HZ
        .iter()
        .map(|&[lo, hi]| BandShare {
            band_hz: [Some(lo), hi.is_finite().then_some(hi)],
            floor_share: floor_energy.share_in(lo, hi),
            seat_share: seat_energy.as_ref().and_then(|e| e.share_in(lo, hi)),
        })
        .collect();
    let mut report = SeatFloorReport {
        weighted_energy_bands,
        connection: point.connection.clone(),
        body: point.body.clone(),
        x_m: point.x_m,
        y_m: point.y_m,
        floor,
        floor_aw_m_per_s2: floor_aw,
        seat_response: point.seat_response.clone(),
        seat_aw_m_per_s2: seat_aw,
        seat_factor,
        payload_kg: point.payload_kg,
        seat_stiffness_n_per_m: k,
        seat_natural_frequency_hz: f_n,
        isolation_frequency_hz: isolation,
        floor_weighted_energy_above_isolation_fraction: above,
        floor_modes_hz,
        warnings: Vec::new(),
        note: SEAT_FLOOR_NOTE.into(),
    };
    report.warnings = seat_floor_warnings(&report);
    report
}

/// The warnings of a `seat_floor` block, each saying what it means for
/// the seat's design:
/// - the seat's natural frequency within [`MODE_PROXIMITY`] of a mode of
///   the floor's body (the seat amplifies that mode's motion);
/// - more than [`ISOLATION_SHARE`] of the floor's weighted energy above
///   `sqrt(2) f_n` (the seat works in its isolation region, where more
///   damping or friction transmits more).
pub fn seat_floor_warnings(r: &SeatFloorReport) -> Vec<String> {
    let mut out = Vec::new();
    let Some(f_n) = r.seat_natural_frequency_hz else { return out };
    for &m in &r.floor_modes_hz {
        if (f_n - m).abs() <= MODE_PROXIMITY * m {
            let near =
                weighted_share_in(&r.floor.psd, (1.0 - MODE_PROXIMITY) * m, (1.0 + MODE_PROXIMITY) * m)
                    .map_or(String::new(), |x| {
                        format!(
                            " (the floor carries {:.1} % of its Wk-weighted energy within 20 % of it)",
                            100.0 * x
                        )
                    });
            out.push(format!(
                "seat `{}`: its natural frequency {f_n:.2} Hz (with its {:.0} kg payload) lies within {:.0} % of the {m:.2} Hz mode of `{}`{near}: the seat amplifies the floor's motion in that mode; move f_n away from it (a softer or stiffer spring) or damp the seat more",
                r.connection,
                r.payload_kg,
                100.0 * MODE_PROXIMITY,
                r.body
            ));
        }
    }
    if let (Some(share), Some(fi)) =
        (r.floor_weighted_energy_above_isolation_fraction, r.isolation_frequency_hz)
    {
        if share > ISOLATION_SHARE {
            out.push(format!(
                "seat `{}`: {:.1} % of the floor's Wk-weighted energy lies above sqrt(2) f_n = {fi:.2} Hz, in the seat's isolation region: there more damping or friction transmits more; a lower f_n, less damping and less friction lower the seat's a_w (watch the stroke and the end stops)",
                r.connection,
                100.0 * share
            ));
        }
    }
    out
}
