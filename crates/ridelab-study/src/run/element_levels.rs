//! Response levels of each force element over a run's statistics window,
//! for the statistical linearisation of the amplitude-dependent elements
//! (`ridelab simulate` writes them to its summary under `elements`;
//! `ridelab modes --linearise-at` reads them back).
//!
//! For every translational connection, over the samples `settle <= t_k <= T`:
//! - `velocity_rms_m_per_s`: r.m.s. of the compression rate
//!   `delta_dot = w_L' - w_U'` (m/s; mean not removed), the level at which the
//!   `c*|v|^beta*sign(v)` dampers are linearised;
//! - `compression_mean_m` and `compression_std_m`: mean and standard
//!   deviation of the compression `delta = w_L - w_U` (m; for a ground end
//!   `w_L` is the terrain elevation under the contact);
//! - for a unilateral contact (Bekker tyre, soil with `unilateral`):
//!   `open_fraction`, the fraction of samples with `delta <= 0` (the
//!   contact is open quasi-statically: the tyre and soil are unloaded at
//!   `delta = 0`; the massless tyre node can lag, so this estimates rather
//!   than counts zero-force time), and `contact_probability_gaussian`,
//!   `Phi(mean/std)`, the probability of `delta > 0` for a Gaussian
//!   compression, which is what the statistical linearisation uses.
//!
//! - for a suspension seat: `end_stops` ([`EndStopLevels`]), the stops'
//!   contacts, largest force and the stroke used, from the samples (a
//!   contact shorter than one sample interval can be missed).
//!
//! [`ElementLevels`] accumulates them online as a [`SampleSink`] (bounded
//! memory, any duration); [`element_levels`] computes them from a recorded
//! run, whose series must then hold every DOF a connection moves with.

use crate::response::{window_start, StudyError};
use ridelab_model::assembly::{End, Inputs};
use ridelab_model::compression::Compressions;
use ridelab_model::elements::{
    gaussian_contact_probability, Element, EndStop, LevelDependence, Linearisation, Linearisations, Motion,
    SuspensionSeat,
};
use ridelab_model::run::{RunOutput, SampleSink};
use ridelab_model::{Assembly, RunError};
use ridelab_terrain::Terrain;

/// The response level of one connection over the statistics window.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ElementLevel {
    /// Connection name (the key of the `elements` block; empty when read back).
    #[serde(skip)]
    pub connection: String,
    /// Element kind as in the vehicle file.
    #[serde(default)]
    pub kind: String,
    /// r.m.s. of the compression rate across the element, m/s.
    pub velocity_rms_m_per_s: f64,
    /// Mean compression, m.
    pub compression_mean_m: f64,
    /// Standard deviation of the compression, m.
    pub compression_std_m: f64,
    /// Unilateral contacts: fraction of samples with compression <= 0, 0..1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_fraction: Option<f64>,
    /// Unilateral contacts: `Phi(mean/std)`, 0..1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_probability_gaussian: Option<f64>,
    /// Suspension seats: end-stop contacts and the stroke used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_stops: Option<EndStopLevels>,
}

/// What a suspension seat's end stops saw over the statistics window
/// (from the samples).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EndStopLevels {
    /// Contacts made with the bump (compression) stop: samples in contact
    /// whose previous sample was not.
    pub compression_stop_contacts: usize,
    /// Contacts made with the top (extension) stop.
    pub extension_stop_contacts: usize,
    /// Both together.
    pub end_stop_contacts: usize,
    /// Fraction of samples with a stop in contact, 0..1.
    pub contact_fraction: f64,
    /// Largest stop force magnitude, N.
    pub max_stop_force_n: f64,
    /// Lowest and highest stroke position `delta - delta_r`, m (positive
    /// toward the bump stop).
    pub stroke_position_range_m: [f64; 2],
    /// Free travel in compression and in extension, m.
    pub free_travel_m: [f64; 2],
    /// Travel used, `(max - min)` stroke position over the stroke, 0.. (above
    /// 1 when the stops are penetrated).
    pub stroke_used_fraction: f64,
}

/// Running values of one suspension seat.
#[derive(Debug, Clone, Copy)]
struct StopSums {
    contacts: [usize; 2],
    in_contact: Option<EndStop>,
    contact_samples: usize,
    max_force: f64,
    range: [f64; 2],
}

impl Default for StopSums {
    fn default() -> Self {
        Self {
            contacts: [0; 2],
            in_contact: None,
            contact_samples: 0,
            max_force: 0.0,
            range: [f64::INFINITY, f64::NEG_INFINITY],
        }
    }
}

impl StopSums {
    fn add(&mut self, seat: &SuspensionSeat, delta: f64, rate: f64) {
        let stop = seat.stop(delta, rate);
        let which = stop.map(|s| s.0);
        if let Some((w, f, _, _)) = stop {
            self.contact_samples += 1;
            self.max_force = self.max_force.max(f.abs());
            if self.in_contact != Some(w) {
                self.contacts[usize::from(w == EndStop::Extension)] += 1;
            }
        }
        self.in_contact = which;
        if let Some(r) = seat.stroke_position_m(delta) {
            self.range = [self.range[0].min(r), self.range[1].max(r)];
        }
    }

    fn levels(&self, seat: &SuspensionSeat, samples: f64) -> EndStopLevels {
        EndStopLevels {
            compression_stop_contacts: self.contacts[0],
            extension_stop_contacts: self.contacts[1],
            end_stop_contacts: self.contacts[0] + self.contacts[1],
            contact_fraction: self.contact_samples as f64 / samples,
            max_stop_force_n: self.max_force,
            stroke_position_range_m: self.range,
            free_travel_m: [seat.compression_travel_m(), seat.extension_travel_m()],
            stroke_used_fraction: (self.range[1] - self.range[0]).max(0.0) / seat.stroke_m,
        }
    }
}

/// Running sums of one connection.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    rate2: f64,
    delta: Moments,
    open: usize,
    stops: Option<StopSums>,
}

/// Running mean and spread of a sequence by sums shifted by its first
/// value `K`, `sum (x_k - K)` and `sum (x_k - K)^2` (T. F. Chan, G. H.
/// Golub, R. J. LeVeque, "Algorithms for computing the sample variance:
/// analysis and recommendations", The American Statistician 37 (1983)
/// 242-247, the shifted data algorithm): the spread of a compression stays
/// accurate where its mean, a spring's static compression, is many times
/// larger, where `E[x^2] - E[x]^2` would cancel; no division per value.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    count: usize,
    /// The shift `K`, the first value.
    shift: f64,
    /// `sum (x_k - K)`.
    sum: f64,
    /// `sum (x_k - K)^2`.
    sum2: f64,
}

impl Moments {
    fn add(&mut self, x: f64) {
        if self.count == 0 {
            self.shift = x;
        }
        self.count += 1;
        let d = x - self.shift;
        self.sum += d;
        self.sum2 += d * d;
    }

    /// The mean (0 for no values).
    fn mean(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        self.shift + self.sum / self.count as f64
    }

    /// The population standard deviation (0 for no values).
    fn std(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let n = self.count as f64;
        let m = self.sum / n;
        (self.sum2 / n - m * m).max(0.0).sqrt()
    }
}

/// Online accumulator of every translational connection's level over the
/// samples with `t >= settle_s` (a [`SampleSink`]; memory independent of
/// the run length).
pub struct ElementLevels<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
    settle_s: f64,
    /// (connection index, sums) of the translational connections.
    sums: Vec<(usize, Sums)>,
    /// Their compressions, all at once.
    compressions: Compressions,
    /// Work arrays: the compressions and their rates at a sample.
    delta: Vec<f64>,
    rate: Vec<f64>,
    samples: usize,
    last_t_s: f64,
}

impl<'a> ElementLevels<'a> {
    /// An accumulator for a run of `asm` on `terrain` (None: flat) at
    /// `speed_m_per_s` (m/s), statistics from `settle_s` (s).
    pub fn new(asm: &'a Assembly, terrain: Option<&'a Terrain>, speed_m_per_s: f64, settle_s: f64) -> Self {
        let sums: Vec<(usize, Sums)> = asm
            .connections
            .iter()
            .enumerate()
            .filter(|(_, c)| c.element.motion() == Motion::Translational)
            .map(|(ci, c)| {
                let stops = matches!(c.element, Element::SuspensionSeat(_)).then(StopSums::default);
                (ci, Sums { stops, ..Sums::default() })
            })
            .collect();
        let indices: Vec<usize> = sums.iter().map(|&(ci, _)| ci).collect();
        Self {
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            settle_s,
            compressions: Compressions::new(asm, &indices),
            delta: vec![0.0; sums.len()],
            rate: vec![0.0; sums.len()],
            sums,
            samples: 0,
            last_t_s: 0.0,
        }
    }

    fn add(&mut self, t_s: f64, y: &[f64]) {
        self.last_t_s = t_s;
        if t_s < self.settle_s - 1e-9 {
            return;
        }
        self.samples += 1;
        self.compressions.eval(self.asm, t_s, y, &self.inputs, &mut self.delta, &mut self.rate);
        for ((ci, s), (&delta, &rate)) in self.sums.iter_mut().zip(self.delta.iter().zip(&self.rate)) {
            if let (Some(stops), Element::SuspensionSeat(seat)) =
                (&mut s.stops, &self.asm.connections[*ci].element)
            {
                stops.add(seat, delta, rate);
            }
            s.rate2 += rate * rate;
            s.delta.add(delta);
            if delta <= 0.0 {
                s.open += 1;
            }
        }
    }

    /// The levels over the samples seen so far.
    pub fn finish(&self) -> Result<Vec<ElementLevel>, StudyError> {
        if self.samples == 0 {
            return Err(StudyError::EmptyWindow { settle_s: self.settle_s, duration_s: self.last_t_s });
        }
        let m = self.samples as f64;
        Ok(self
            .sums
            .iter()
            .map(|(ci, s)| {
                let (ci, s) = (*ci, s);
                let c = &self.asm.connections[ci];
                let (mean, std) = (s.delta.mean(), s.delta.std());
                let uni = c.element.is_unilateral_contact();
                ElementLevel {
                    connection: c.name.clone(),
                    kind: c.element.kind_name().to_string(),
                    velocity_rms_m_per_s: (s.rate2 / m).sqrt(),
                    compression_mean_m: mean,
                    compression_std_m: std,
                    open_fraction: uni.then_some(s.open as f64 / m),
                    contact_probability_gaussian: uni.then(|| gaussian_contact_probability(mean, std)),
                    end_stops: match (&s.stops, &c.element) {
                        (Some(st), Element::SuspensionSeat(seat)) => Some(st.levels(seat, m)),
                        _ => None,
                    },
                }
            })
            .collect())
    }
}

impl SampleSink for ElementLevels<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], _dy: &[f64]) -> Result<(), RunError> {
        self.add(t_s, y);
        Ok(())
    }
}

/// Response levels of every translational connection of `asm` in run
/// `out` (made on `terrain` at `speed_m_per_s`, m/s) over `[settle_s, T]`.
/// Every DOF a translational connection moves with must have been recorded.
pub fn element_levels(
    asm: &Assembly,
    out: &RunOutput,
    terrain: Option<&Terrain>,
    speed_m_per_s: f64,
    settle_s: f64,
) -> Result<Vec<ElementLevel>, StudyError> {
    let n = asm.n_dof();
    let mut series_of = vec![None; n];
    for (k, s) in out.series.iter().enumerate() {
        series_of[s.dof] = Some(k);
    }
    for c in asm.connections.iter().filter(|c| c.element.motion() == Motion::Translational) {
        let mut dofs: Vec<usize> = c.upper.terms().map(|(j, _)| j).collect();
        if let End::Body(r) = &c.lower {
            dofs.extend(r.terms().map(|(j, _)| j));
        }
        if let Some(&d) = dofs.iter().find(|&&d| series_of[d].is_none()) {
            return Err(StudyError::ConnectionNotRecorded {
                connection: c.name.clone(),
                dof: asm.dof_names[d].clone(),
            });
        }
    }
    let mut acc = ElementLevels::new(asm, terrain, speed_m_per_s, settle_s);
    let mut y = vec![0.0; asm.n_state()];
    let start = window_start(&out.time_s, settle_s);
    for k in start..out.time_s.len() {
        for s in &out.series {
            y[s.dof] = s.displacement[k];
            y[n + s.dof] = s.velocity[k];
        }
        acc.add(out.time_s[k], &y);
    }
    if let Some(&t) = out.time_s.last() {
        acc.last_t_s = t;
    }
    acc.finish()
}

/// Why response levels cannot linearise a vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LevelError {
    /// No level for an amplitude-dependent connection.
    #[error("missing field `elements.{connection}.{field}`")]
    Missing {
        /// Connection name.
        connection: String,
        /// The level it needs.
        field: &'static str,
    },
    /// A level that is not a finite number >= 0 where it must be.
    #[error("field `elements.{connection}.{field}` is {value}, not a finite number{}", if *.value < 0.0 { " >= 0" } else { "" })]
    Bad {
        /// Connection name.
        connection: String,
        /// The level.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// The statistical linearisation of each amplitude-dependent connection of
/// `asm` at its response level in a run (`levels`, connection name ->
/// level; `ridelab simulate`'s `elements`): a damper gets the Gaussian
/// equivalent damping at its velocity r.m.s., a unilateral contact its
/// stiffness times `P(delta > 0) = Phi(mean/std)` of its compression; the
/// linear connections their tangent.
pub fn linearisations_at(
    asm: &Assembly,
    levels: &std::collections::BTreeMap<String, ElementLevel>,
) -> Result<Linearisations, LevelError> {
    let mut lins = Vec::with_capacity(asm.connections.len());
    for c in &asm.connections {
        let LevelDependence { velocity, contact } = c.element.level_dependence();
        if !velocity && !contact {
            lins.push(Linearisation::Tangent);
            continue;
        }
        let level = |field: &'static str| -> Result<&ElementLevel, LevelError> {
            levels.get(&c.name).ok_or_else(|| LevelError::Missing { connection: c.name.clone(), field })
        };
        let check = |field: &'static str, value: f64, non_negative: bool| {
            if value.is_finite() && (!non_negative || value >= 0.0) {
                Ok(value)
            } else {
                Err(LevelError::Bad { connection: c.name.clone(), field, value })
            }
        };
        let sigma = if velocity {
            let f = "velocity_rms_m_per_s";
            check(f, level(f)?.velocity_rms_m_per_s, true)?
        } else {
            0.0
        };
        let p = if contact {
            let l = level("compression_mean_m")?;
            let mean = check("compression_mean_m", l.compression_mean_m, false)?;
            let std = check("compression_std_m", l.compression_std_m, true)?;
            gaussian_contact_probability(mean, std)
        } else {
            1.0
        };
        lins.push(Linearisation::Gaussian { velocity_rms_m_per_s: sigma, contact_probability: p });
    }
    Ok(Linearisations::PerConnection(lins))
}

#[cfg(test)]
mod tests {
    use super::Moments;

    /// A small oscillation about a large mean (a stiff spring's static
    /// compression): the shifted sums' spread equals the analytic `a / sqrt(2)` of
    /// a sine over whole periods, where `E[x^2] - E[x]^2` loses about 1e-3
    /// of it to cancellation on this sequence.
    #[test]
    fn spread_of_a_small_oscillation_about_a_large_mean() {
        let (mean, a) = (0.05, 1e-7);
        let mut m = Moments::default();
        for k in 0..6400 {
            m.add(mean + a * (2.0 * std::f64::consts::PI * k as f64 / 64.0).sin());
        }
        let want = a / 2f64.sqrt();
        assert!((m.std() / want - 1.0).abs() < 1e-9, "std {} against {want}", m.std());
        assert!((m.mean() / mean - 1.0).abs() < 1e-14, "mean {}", m.mean());
        assert_eq!((Moments::default().mean(), Moments::default().std()), (0.0, 0.0));
    }
}
