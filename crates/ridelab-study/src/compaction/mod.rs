//! The drum as compaction engineers see it, for a simulated run:
//! compaction meter values from the drum's vertical acceleration, the share
//! of time the soil carries load, and the drum's operating mode
//! (`compaction` in `ridelab simulate --json`).
//!
//! [`CompactionMeter`] is a [`SampleSink`]. It is active for a vehicle with
//! `elastoplastic_soil` connections and a rotating eccentric, and it takes
//! every sample from `settle_s` on:
//! - **The drum's vertical acceleration** `a_d`. This is the mean of the
//!   upper points' accelerations over the soil connections, which is the drum
//!   centre for two symmetric halves. It gives CMV and RMV
//!   ([`ridelab_signal::compaction`]) at the eccentric's frequency.
//! - **Each soil element's force.** What it means depends on what the soil
//!   law can do (`unilateral` in `elastoplastic_soil`):
//!   - a unilateral element can let go of the drum: it is off the soil
//!     (lifted) where its force is at most 0 N;
//!   - a bilateral element cannot: where its force is below 0 N it pulls
//!     the drum down (tension), and it is never lifted.
//!
//!   `contact_fraction` is the share of samples in contact and
//!   `tension_fraction` the share in tension, each averaged over the soil
//!   elements.
//! - **The soil compression at the excitation phase.** This is a Poincaré
//!   section. The mean compression over the soil elements is taken without
//!   its slow part, its moving average over two excitation periods (which
//!   removes the ride motion and keeps the harmonics of f/2). It is then
//!   interpolated (Catmull-Rom) at the times where the eccentric's phase
//!   `ω t + φ` is a whole number of turns.
//!
//! # The operating mode (ridelab's rule, after Adam and Kopf; Anderegg and Kaufmann 2004)
//! The one rule, [`DrumMode::named`] (shared with a measured drum). Let `m_P`
//! be the median of `|p_{j+P} - p_j|` over the Poincaré points `p_j`, and `S`
//! the standard deviation of that fast compression over the window. The
//! rules are applied in this order:
//! 1. `contact`: no unilateral soil element is ever lifted. A bilateral soil
//!    is always in contact; no lift-off mode is named for it.
//! 2. `rocking`: of the samples where some element is lifted, more than half
//!    have exactly one lifted (the halves lift off in turn). This needs two
//!    or more unilateral soil elements.
//! 3. `partial_uplift`: period 1, `m_1 ≤ 5 % S`.
//! 4. `double_jump`: period 2, `m_2 ≤ 5 % S` (with `m_1` above it): the odd
//!    and even cycles differ, which puts a line at f/2.
//! 5. `periodic`: the smallest period P of 3 to 8 with `m_P ≤ 5 % S`
//!    (period 4 is the next doubling).
//! 6. `chaotic`: none of these periods.
//!
//! The bound of 5 % is ridelab's, and the report states it. The rules are
//! checked on cases built to be in each regime (`tests/compaction.rs`).

use ridelab_model::assembly::Inputs;
use ridelab_model::plausible::Plausible;
use ridelab_model::run::SampleSink;
use ridelab_model::vehicle::LoadLaw;
use ridelab_model::vehicle::BODY_MASS_RANGE_KG;
use ridelab_model::{Assembly, RunError};
use ridelab_signal::compaction::{
    ammann_soil_stiffness, CompactionValues, DrumObservation, HarmonicStream, HARMONIC_ORDERS,
};
use ridelab_signal::drum_contact::DrumParameters;
use ridelab_signal::poincare::{
    catmull_rom4, period_of_changes, FastPart, MedianSketch, PeriodTest, RunningSpread, MAX_PERIOD,
    MEDIAN_EXACT_VALUES, MEDIAN_MAX_BUCKETS,
};
use ridelab_terrain::Terrain;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::PI;

pub use ridelab_signal::compaction::DrumMode;

pub use ridelab_signal::poincare::PERIOD_BOUND;

/// What `compaction` in `simulate --json` reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactionReport {
    /// CMV `300 A_2f / A_f` of the drum's vertical acceleration, dimensionless.
    pub cmv: f64,
    /// RMV `A_{f/2} / A_f`, dimensionless.
    pub rmv: f64,
    /// Some soil element can let go of the drum (`unilateral`). False for a
    /// bilateral soil, which pulls instead and is never named as lifting off.
    #[serde(default = "can_lift_default")]
    pub soil_can_lift: bool,
    /// Share of the statistics window with the soil in contact, averaged
    /// over the soil elements, 0..1: a unilateral element while its force
    /// is above 0 N, a bilateral one always.
    pub contact_fraction: f64,
    /// Each soil element's share, by connection name.
    pub contact_fraction_by_element: std::collections::BTreeMap<String, f64>,
    /// Share of the statistics window with the soil in tension (pulling the
    /// drum down, force at most 0 N), averaged over the soil elements, 0..1.
    /// Only a bilateral element can be; a real soil cannot pull.
    #[serde(default)]
    pub tension_fraction: f64,
    /// The operating mode.
    pub mode: DrumMode,
    /// Excitation cycles in the window with some unilateral soil element
    /// lifted at some sample (0 for a bilateral soil).
    pub contact_loss_cycles: usize,
    /// Excitation cycles in the window with some bilateral soil element in
    /// tension at some sample.
    #[serde(default)]
    pub tension_cycles: usize,
    /// Excitation cycles in the window (Poincaré points).
    pub cycles: usize,
    /// `m_1 / S`, `m_2 / S` and `m_4 / S`: the median change of the Poincaré
    /// points over one, two and four cycles, relative to the fast
    /// compression's standard deviation `S`.
    pub poincare_change: [f64; 3],
    /// The period of the Poincaré points in excitation cycles (the smallest
    /// of 1 to 8; None: none of them).
    pub period: Option<u32>,
    /// The compression's amplitude at the excitation frequency `A`, m.
    pub compression_amplitude_m: f64,
    /// The soil's stiffness as the drum sees it (Ammann's `k_B`):
    /// `ω² (m_d + m_e e cos λ / X)`, with `X` the drum's displacement
    /// amplitude at `f` and `λ` its phase lag behind the eccentric force, N/m.
    /// It holds in continuous contact (it is the real part of the dynamic
    /// stiffness on the drum, the frame's share included); None when
    /// the drum loses contact.
    pub soil_stiffness_n_per_m: Option<f64>,
    /// The drum's mass `m_d` in `k_B`, kg (the first soil connection's body).
    pub drum_mass_kg: f64,
    /// The harmonics of the drum's vertical acceleration (m/s²) and the
    /// frequency used.
    pub drum_acceleration: CompactionValues,
    /// The rule, in words.
    pub rule: String,
}

fn can_lift_default() -> bool {
    true
}

/// What the meter observes, in words (the report's `rule` is this, then [`DrumMode::RULE`]).
pub const OBSERVATIONS: &str = "a unilateral soil element is off the soil (lifted) where its force is at most 0; a bilateral one cannot lift and is in tension there; the Poincare points are the soil compression less its moving average over two excitation periods, at the eccentric's phase";

/// The rule of [`DrumMode`] for a simulated drum, in words, for the report.
pub fn mode_rule() -> String {
    format!("{OBSERVATIONS}; mode: {}", DrumMode::RULE)
}

/// Whole sub-harmonic periods `2/f` the harmonic fit needs
/// ([`ridelab_signal::compaction::harmonics`]).
pub const MIN_SUBHARMONIC_PERIODS: usize = 4;

/// Why a run with a drum on soil and an eccentric has no compaction report
/// (a warning of the run instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoCompactionReport {
    /// The highest harmonic fitted, `3 f`, is not below the Nyquist frequency.
    #[error("compaction: no report: the drum's harmonics reach 3 f = {top_hz} Hz (the eccentric at {frequency_hz} Hz), not below the Nyquist frequency {} Hz of the {sample_rate_hz} Hz samples; sample at more than {} Hz or lower the eccentric's frequency", sample_rate_hz / 2.0, 2.0 * top_hz)]
    AboveNyquist {
        /// The eccentric's frequency `f`, Hz.
        frequency_hz: f64,
        /// `3 f`, Hz.
        top_hz: f64,
        /// The run's sample rate, Hz.
        sample_rate_hz: f64,
    },
    /// The statistics window holds fewer than [`MIN_SUBHARMONIC_PERIODS`]
    /// periods of `f/2`.
    #[error("compaction: no report: the statistics window of {window_s:.3} s holds {periods} periods of f/2 = {half_hz} Hz; the harmonic fit needs at least 4 ({needed_s:.3} s): lengthen the run or start the statistics earlier")]
    TooShort {
        /// The window's length (samples from the settle time on), s.
        window_s: f64,
        /// Its whole periods of `f/2`.
        periods: usize,
        /// `f/2`, Hz.
        half_hz: f64,
        /// The shortest window with 4 periods, s.
        needed_s: f64,
    },
    /// The fit refused the drum's signals (e.g. a value not finite).
    #[error("compaction: no report: {0}")]
    Signal(String),
}

/// Online collector of a run's drum signals (a [`SampleSink`]), in memory
/// independent of the run's length: the harmonic fits by their normal
/// equations summed as the samples come ([`HarmonicStream`]), the fast
/// compression by a moving window ([`FastPart`]) and its spread online, the
/// Poincaré points' changes into bounded medians ([`MedianSketch`]), the
/// contact counted per element and per cycle. Its report is the one the
/// same samples held whole would give: the same numbers, except `S` (and so
/// `poincare_change`) up to rounding (a running variance), and the medians
/// within [`ridelab_signal::poincare::MEDIAN_RELATIVE_ACCURACY`] beyond
/// [`ridelab_signal::poincare::MEDIAN_EXACT_VALUES`] cycles.
pub struct CompactionMeter<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
    settle_s: f64,
    /// The soil connections' indices.
    soil: Vec<usize>,
    /// Bit i set when soil element i is unilateral (can lift).
    lift_mask: u64,
    /// Excitation frequency (Hz) and phase (rad).
    frequency_hz: f64,
    phase_rad: f64,
    eccentric_moment_kg_m: f64,
    drum_mass_kg: f64,
    sample_rate_hz: f64,
    /// The drum's vertical acceleration's harmonics.
    acceleration: HarmonicStream,
    /// The mean soil compression's harmonics.
    compression: HarmonicStream,
    /// The compression less its slow part.
    fast: FastPart,
    /// The Poincaré section and the contact per cycle.
    section: Section,
    /// Samples taken.
    samples: usize,
    /// Per soil element: samples with it pushing no load (force at most 0:
    /// lifted if unilateral, in tension if bilateral).
    unloaded_samples: Vec<u64>,
    /// Samples with some unilateral element lifted, and with exactly one.
    some_lifted: u64,
    one_lifted: u64,
    /// The last sample with some unilateral element lifted, and with some
    /// bilateral element in tension.
    last_lifted: Option<usize>,
    last_tension: Option<usize>,
    scratch: Vec<f64>,
    first_t_s: Option<f64>,
}

/// One excitation cycle from a whole turn of the eccentric to the next.
#[derive(Debug, Clone, Copy)]
struct Cycle {
    /// Its first sample (floor) and the sample after its last (ceil), from
    /// the window's first sample.
    k_start: f64,
    k_end: f64,
    /// The turn's fractional sample index.
    x: f64,
    /// The fast compression at the turn (Catmull-Rom), once known.
    point: Option<f64>,
    /// Whether some unilateral soil element is lifted, and whether some
    /// bilateral one is in tension, at one of its samples, once known.
    loss: Option<(bool, bool)>,
}

/// The Poincaré section as it is built: the cycles not yet counted, the
/// last fast samples and points, and the medians of the points' changes.
#[derive(Debug, Clone, Default)]
struct Section {
    /// The next turn (a whole number of turns of `ω t + φ`).
    next_turn: f64,
    pending: VecDeque<Cycle>,
    /// The last four fast samples, by index.
    fast_tail: VecDeque<(usize, f64)>,
    /// The fast compression's spread `S`.
    spread: RunningSpread,
    /// The last [`MAX_PERIOD`] points counted.
    last_points: VecDeque<f64>,
    /// `|p_{j+P} - p_j|` for P = 1 ..= [`MAX_PERIOD`].
    changes: [MedianSketch; MAX_PERIOD as usize],
    /// Cycles counted, those with contact lost and those with tension.
    cycles: usize,
    loss_cycles: usize,
    tension_cycles: usize,
}

impl Section {
    /// Takes the fast sample `i`: the spread, and the point of any cycle
    /// whose four samples it completes.
    fn take_fast(&mut self, i: usize, v: f64) {
        self.spread.push(v);
        if self.fast_tail.len() == 4 {
            self.fast_tail.pop_front();
        }
        self.fast_tail.push_back((i, v));
        if self.fast_tail.len() < 4 {
            return;
        }
        for c in self.pending.iter_mut().filter(|c| c.point.is_none()) {
            // As `catmull_rom` (its clamp at the end cannot bind on a cycle counted).
            let at = (c.x.floor() as usize).max(1);
            if at + 2 == i {
                let p = [self.fast_tail[0].1, self.fast_tail[1].1, self.fast_tail[2].1, self.fast_tail[3].1];
                c.point = Some(catmull_rom4(p, c.x - at as f64));
            }
        }
    }

    /// Counts the first pending cycles that are complete while the window
    /// holds `n` samples or more (`n` exactly when `last`): the point and the
    /// contact known, and two samples beyond the cycle's end.
    fn count(&mut self, n: usize) {
        while let Some(c) = self.pending.front() {
            let (Some(p), Some((loss, tension))) = (c.point, c.loss) else { break };
            if c.k_end as usize + 2 >= n {
                break;
            }
            self.pending.pop_front();
            for (sketch, lag) in self.changes.iter_mut().zip(1..) {
                if self.last_points.len() >= lag {
                    sketch.push((p - self.last_points[self.last_points.len() - lag]).abs());
                }
            }
            if self.last_points.len() == MAX_PERIOD as usize {
                self.last_points.pop_front();
            }
            self.last_points.push_back(p);
            self.cycles += 1;
            self.loss_cycles += usize::from(loss);
            self.tension_cycles += usize::from(tension);
        }
    }
}

impl<'a> CompactionMeter<'a> {
    /// A meter for a run of `asm` (from `vehicle_loads`' first rotating
    /// eccentric) at `sample_rate_hz`, or None when the vehicle has no soil
    /// connection or no eccentric.
    pub fn new(
        asm: &'a Assembly,
        loads: &[ridelab_model::vehicle::LoadDef],
        terrain: Option<&'a Terrain>,
        speed_m_per_s: f64,
        settle_s: f64,
        sample_rate_hz: f64,
    ) -> Option<Self> {
        let soil: Vec<usize> = asm
            .connections
            .iter()
            .enumerate()
            .filter(|(_, c)| c.element.kind_name() == "elastoplastic_soil")
            .map(|(i, _)| i)
            .take(64)
            .collect();
        let LoadLaw::RotatingEccentric(e) = &loads.first()?.law;
        if soil.is_empty() || e.frequency_hz <= 0.0 || e.eccentric_moment_kg_m <= 0.0 {
            return None;
        }
        // The drum's vertical DOF: the term of unit coefficient of the first
        // soil connection's upper point.
        let dof = asm.connections[soil[0]].upper.terms().find(|(_, c)| *c == 1.0).map(|(j, _)| j)?;
        let drum_mass_kg = 1.0 / asm.inverse_mass()[dof];
        let lift_mask = soil
            .iter()
            .enumerate()
            .filter(|(_, c)| asm.connections[**c].element.is_unilateral_contact())
            .fold(0u64, |m, (i, _)| m | 1 << i);
        let (fs, f) = (sample_rate_hz, e.frequency_hz);
        Some(Self {
            lift_mask,
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            settle_s,
            unloaded_samples: vec![0; soil.len()],
            soil,
            frequency_hz: f,
            phase_rad: e.phase_rad,
            eccentric_moment_kg_m: e.eccentric_moment_kg_m,
            drum_mass_kg,
            sample_rate_hz,
            acceleration: HarmonicStream::new(fs, f),
            // The same sample times as the acceleration: its Gram matrix is shared.
            compression: HarmonicStream::new_sharing_gram(fs, f),
            fast: FastPart::new((2.0 * fs / f).round() as usize),
            section: Section::default(),
            samples: 0,
            some_lifted: 0,
            one_lifted: 0,
            last_lifted: None,
            last_tension: None,
            scratch: vec![0.0; asm.n_internal().max(1)],
            first_t_s: None,
        })
    }

    /// The most this meter keeps, bytes, whatever the run's length: the
    /// [`MAX_PERIOD`] medians' values held exactly, or their buckets, and the moving
    /// window of the fast compression (each with `Vec` growth's doubling).
    pub fn max_bytes(&self) -> f64 {
        let window = (2.0 * self.sample_rate_hz / self.frequency_hz).round().max(1.0);
        // A bucket: its key and count in a B-tree node, with the node's share.
        const BUCKET_BYTES: f64 = 48.0;
        let medians = f64::from(MAX_PERIOD)
            * (2.0 * 8.0 * MEDIAN_EXACT_VALUES as f64).max(BUCKET_BYTES * MEDIAN_MAX_BUCKETS as f64);
        medians + 2.0 * 16.0 * window + 4096.0
    }

    /// Opens every cycle that starts by sample `n` (and the first).
    fn open_cycles(&mut self, t0: f64) {
        let (fs, w) = (self.sample_rate_hz, 2.0 * PI * self.frequency_hz);
        let s = &mut self.section;
        while s.pending.back().is_none_or(|c| c.k_start <= self.samples as f64) {
            let j = s.next_turn;
            let t = (2.0 * PI * j - self.phase_rad) / w;
            let next = (2.0 * PI * (j + 1.0) - self.phase_rad) / w;
            let (k_start, k_end) = (((t - t0) * fs).floor(), ((next - t0) * fs).ceil());
            s.pending.push_back(Cycle { k_start, k_end, x: (t - t0) * fs, point: None, loss: None });
            s.next_turn += 1.0;
        }
    }

    /// The report over the samples seen, or why there is none (the drum's
    /// harmonics above the Nyquist frequency, a window too short for them).
    pub fn finish(&self) -> Result<CompactionReport, NoCompactionReport> {
        let n = self.samples;
        let (fs, f) = (self.sample_rate_hz, self.frequency_hz);
        let top_hz = HARMONIC_ORDERS[HARMONIC_ORDERS.len() - 1] * f;
        if top_hz >= fs / 2.0 {
            return Err(NoCompactionReport::AboveNyquist { frequency_hz: f, top_hz, sample_rate_hz: fs });
        }
        let periods = (n as f64 * 0.5 * f / fs).floor() as usize;
        if periods < MIN_SUBHARMONIC_PERIODS {
            return Err(NoCompactionReport::TooShort {
                window_s: n as f64 / fs,
                periods,
                half_hz: 0.5 * f,
                needed_s: MIN_SUBHARMONIC_PERIODS as f64 / (0.5 * f),
            });
        }
        let signal = |e: ridelab_signal::SignalError| NoCompactionReport::Signal(e.to_string());
        let values = self.acceleration.values().map_err(signal)?;
        let names = |i: usize| self.asm.connections[self.soil[i]].name.clone();
        let (lift, tension) = (self.lift_mask, !self.lift_mask);
        let share = |i: usize| self.unloaded_samples[i] as f64 / n as f64;
        let by_element: std::collections::BTreeMap<String, f64> = (0..self.soil.len())
            .map(|i| (names(i), if lift & (1 << i) != 0 { 1.0 - share(i) } else { 1.0 }))
            .collect();
        let contact_fraction = by_element.values().sum::<f64>() / by_element.len() as f64;
        let tension_fraction =
            (0..self.soil.len()).filter(|i| tension & (1 << i) != 0).map(share).sum::<f64>()
                / self.soil.len() as f64;
        // The Poincaré section of the fast compression: its last samples.
        let (mut fast, mut section) = (self.fast.clone(), self.section.clone());
        fast.finish(|i, v| section.take_fast(i, v));
        section.count(n);
        let t0 = self.first_t_s.unwrap_or(self.settle_s);
        let w = 2.0 * PI * self.frequency_hz;
        let (amplitude_harmonics, _) =
            self.compression.finish_with_gram_of(&self.acceleration).map_err(signal)?;
        let amplitude = amplitude_harmonics.iter().find(|h| h.order == 1.0).map_or(0.0, |h| h.amplitude);
        let medians: [Option<f64>; MAX_PERIOD as usize] =
            std::array::from_fn(|i| (!section.changes[i].is_empty()).then(|| section.changes[i].median()));
        let PeriodTest { period, change } = period_of_changes(&medians, section.spread.std_dev());
        let mode = DrumMode::named(&DrumObservation {
            soil_can_lift: lift != 0,
            lift_seen: self.some_lifted > 0,
            halves_in_turn: lift.count_ones() >= 2 && 2 * self.one_lifted > self.some_lifted,
            period,
        });
        // Ammann's k_B from the fundamental of the acceleration, fitted with
        // t from the window's first sample t0: the force's phase is ω t0 + φ.
        let h = values.harmonics.iter().find(|h| h.order == 1.0).expect("the fundamental is fitted");
        let ammann = ammann_soil_stiffness(
            self.frequency_hz,
            self.drum_mass_kg,
            self.eccentric_moment_kg_m,
            h,
            w * t0 + self.phase_rad,
            mode == DrumMode::Contact,
        );
        Ok(CompactionReport {
            soil_stiffness_n_per_m: ammann.soil_stiffness_n_per_m,
            soil_can_lift: lift != 0,
            tension_fraction,
            tension_cycles: section.tension_cycles,
            drum_mass_kg: self.drum_mass_kg,
            cmv: values.cmv,
            rmv: values.rmv,
            contact_fraction,
            contact_fraction_by_element: by_element,
            mode,
            contact_loss_cycles: section.loss_cycles,
            cycles: section.cycles,
            poincare_change: change,
            period,
            compression_amplitude_m: amplitude,
            drum_acceleration: values,
            rule: mode_rule(),
        })
    }

    /// The drum's vertical acceleration (m/s²), the mean soil compression
    /// (m) and the unloaded elements (bit i: element i) at one sample.
    fn sample(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> (f64, f64, u64) {
        let n = self.asm.n_dof();
        let (mut acc, mut delta, mut unloaded) = (0.0, 0.0, 0u64);
        for (i, &ci) in self.soil.iter().enumerate() {
            let c = &self.asm.connections[ci];
            let k = self.asm.connection_kinematics(ci, t_s, y, &self.inputs);
            let ns = c.element.n_states();
            let o = 2 * n + c.state_offset;
            let force = c.element.force(&k, &y[o..o + ns], &mut self.scratch[..ns]);
            if force <= 0.0 {
                unloaded |= 1 << i;
            }
            acc += c.upper.dot(&dy[n..2 * n]);
            delta += k.delta();
        }
        let m = self.soil.len() as f64;
        (acc / m, delta / m, unloaded)
    }
}

impl SampleSink for CompactionMeter<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        if t_s < self.settle_s - 1e-9 {
            return Ok(());
        }
        let t0 = *self.first_t_s.get_or_insert(t_s);
        if self.samples == 0 {
            let w = 2.0 * PI * self.frequency_hz;
            self.section.next_turn = ((w * t0 + self.phase_rad) / (2.0 * PI)).ceil();
        }
        let (acc, delta, unloaded) = self.sample(t_s, y, dy);
        let k = self.samples;
        self.acceleration.push(acc);
        self.compression.push(delta);
        let lifted = unloaded & self.lift_mask;
        if lifted != 0 {
            self.some_lifted += 1;
            self.one_lifted += u64::from(lifted.count_ones() == 1);
            self.last_lifted = Some(k);
        }
        if unloaded & !self.lift_mask != 0 {
            self.last_tension = Some(k);
        }
        if unloaded != 0 {
            for (i, u) in self.unloaded_samples.iter_mut().enumerate() {
                *u += (unloaded >> i) & 1;
            }
        }
        self.samples += 1;
        self.open_cycles(t0);
        // The contact of every cycle whose samples are all in.
        let (lifted, tension) = (self.last_lifted, self.last_tension);
        for c in
            self.section.pending.iter_mut().filter(|c| c.loss.is_none() && c.k_end <= self.samples as f64)
        {
            let since_start = |u: Option<usize>| u.is_some_and(|u| u as f64 >= c.k_start.max(0.0));
            c.loss = Some((since_start(lifted), since_start(tension)));
        }
        let section = &mut self.section;
        self.fast.push(delta, |i, v| section.take_fast(i, v));
        section.count(self.samples);
        Ok(())
    }
}

/// The plausible ranges of a measured drum's masses and load
/// ([`ridelab_signal::drum_contact::DrumParameters`], the options of
/// `ridelab compaction`; [`ridelab_model::plausible`]): outside them the
/// analysis still runs, and warns. The masses share a body's range
/// ([`ridelab_model::vehicle::BODY_MASS_RANGE_KG`]).
pub const MEASURED_DRUM_PLAUSIBLE: &[Plausible<DrumParameters>] = &[
    Plausible {
        field: "drum_mass_kg",
        unit: "kg",
        min: BODY_MASS_RANGE_KG.0,
        max: BODY_MASS_RANGE_KG.1,
        why: "a roller drum's mass, about 300 kg (walk-behind) to 15 t; outside is a unit slip (g or t for kg)",
        value: |p| Some(p.drum_mass_kg),
    },
    Plausible {
        field: "static_load_n",
        unit: "N",
        min: 1e3,
        max: 2e6,
        why: "the weight a drum puts on the soil, (m_d + m_f) g, about 3 kN to 300 kN; outside is a unit slip (kN for N, or a mass in kg)",
        value: |p| Some(p.static_load_n),
    },
    Plausible {
        field: "frame_mass_kg",
        unit: "kg",
        min: BODY_MASS_RANGE_KG.0,
        max: BODY_MASS_RANGE_KG.1,
        why: "the frame's mass on a drum, a body's",
        value: |p| p.frame_mass_kg,
    },
];

#[cfg(test)]
mod mode_key_tests {
    use super::DrumMode;

    /// `key` is the serde name and `ALL` is in declared order (`mode as u8`).
    #[test]
    fn keys_are_the_serde_names_in_order() {
        for (i, m) in DrumMode::ALL.iter().enumerate() {
            assert_eq!(serde_json::to_value(m).unwrap(), m.key());
            assert_eq!(*m as usize, i);
        }
    }
}

#[cfg(test)]
mod streaming_tests {
    use super::*;
    use crate::scenario::{Scenario, SoilContact};
    use ridelab_signal::compaction::{compaction_values, harmonics};
    use ridelab_signal::poincare::{catmull_rom, period_test, std_dev, without_slow_part};

    /// A meter that also keeps every sample's drum signals, for the oracle.
    struct Kept<'a> {
        meter: CompactionMeter<'a>,
        acceleration: Vec<f64>,
        compression: Vec<f64>,
        unloaded: Vec<u64>,
    }

    impl SampleSink for Kept<'_> {
        fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
            if t_s >= self.meter.settle_s - 1e-9 {
                let (a, d, u) = self.meter.sample(t_s, y, dy);
                self.acceleration.push(a);
                self.compression.push(d);
                self.unloaded.push(u);
            }
            self.meter.push(t_s, y, dy)
        }
    }

    /// The report from every sample held whole (the meter as it was before
    /// it streamed): the oracle of the streaming one.
    fn whole(k: &Kept) -> CompactionReport {
        let m = &k.meter;
        let fs = m.sample_rate_hz;
        let values = compaction_values(&k.acceleration, fs, Some(m.frequency_hz)).unwrap();
        let n = k.unloaded.len();
        let (lift, tension) = (m.lift_mask, !m.lift_mask);
        let share = |i: usize| k.unloaded.iter().filter(|u| *u & (1 << i) != 0).count() as f64 / n as f64;
        let by_element = (0..m.soil.len())
            .map(|i| {
                let contact = if lift & (1 << i) != 0 { 1.0 - share(i) } else { 1.0 };
                (m.asm.connections[m.soil[i]].name.clone(), contact)
            })
            .collect::<std::collections::BTreeMap<_, _>>();
        let contact_fraction = by_element.values().sum::<f64>() / by_element.len() as f64;
        let tension_fraction = (0..m.soil.len()).filter(|i| tension & (1 << i) != 0).map(share).sum::<f64>()
            / m.soil.len() as f64;
        let some_lifted = k.unloaded.iter().filter(|u| **u & lift != 0).count();
        let one_lifted = k.unloaded.iter().filter(|u| (**u & lift).count_ones() == 1).count();
        let mut tension_cycles = 0;
        let fast = without_slow_part(&k.compression, (2.0 * fs / m.frequency_hz).round() as usize);
        let t0 = m.first_t_s.unwrap();
        let w = 2.0 * PI * m.frequency_hz;
        let mut j = ((w * t0 + m.phase_rad) / (2.0 * PI)).ceil();
        let (mut points, mut loss_cycles) = (Vec::new(), 0);
        loop {
            let t = (2.0 * PI * j - m.phase_rad) / w;
            let next = (2.0 * PI * (j + 1.0) - m.phase_rad) / w;
            let (k_start, k_end) = (((t - t0) * fs).floor(), ((next - t0) * fs).ceil());
            if k_end as usize + 2 >= n {
                break;
            }
            points.push(catmull_rom(&fast, (t - t0) * fs));
            let cycle = &k.unloaded[k_start.max(0.0) as usize..k_end as usize];
            loss_cycles += usize::from(cycle.iter().any(|u| *u & lift != 0));
            tension_cycles += usize::from(cycle.iter().any(|u| *u & tension != 0));
            j += 1.0;
        }
        let (h, _) = harmonics(&k.compression, fs, m.frequency_hz).unwrap();
        let PeriodTest { period, change } = period_test(&points, std_dev(&fast));
        let mut report = m.finish().unwrap();
        assert_eq!(report.soil_can_lift, lift != 0);
        report.cmv = values.cmv;
        report.rmv = values.rmv;
        report.drum_acceleration = values;
        report.contact_fraction = contact_fraction;
        report.contact_fraction_by_element = by_element;
        report.tension_fraction = tension_fraction;
        report.tension_cycles = tension_cycles;
        report.mode = DrumMode::named(&DrumObservation {
            soil_can_lift: lift != 0,
            lift_seen: some_lifted > 0,
            halves_in_turn: lift.count_ones() >= 2 && 2 * one_lifted > some_lifted,
            period,
        });
        report.contact_loss_cycles = loss_cycles;
        report.cycles = points.len();
        report.poincare_change = change;
        report.period = period;
        report.compression_amplitude_m = h.iter().find(|h| h.order == 1.0).unwrap().amplitude;
        report
    }

    /// The streaming meter gives the report of the samples held whole: every
    /// number the same, bit for bit, but the Poincaré changes relative to `S`
    /// (a running variance), within 1e-12; on the preset in contact
    /// (bilateral) and losing it (unilateral), whose drum is chaotic.
    #[test]
    fn the_streamed_report_is_the_one_of_the_samples_held_whole() {
        for contact in [SoilContact::Bilateral, SoilContact::Unilateral] {
            let s = Scenario { duration_s: 25.0, soil_contact: Some(contact), ..Default::default() };
            let p = s.prepare().unwrap();
            let terrain = p.profile(0, 1.0).unwrap();
            let meter = CompactionMeter::new(
                &p.assembly,
                &p.vehicle.loads,
                terrain.as_ref(),
                s.speed_m_per_s,
                s.settle_s,
                s.sample_rate_hz,
            )
            .unwrap();
            let mut kept = Kept { meter, acceleration: vec![], compression: vec![], unloaded: vec![] };
            ridelab_model::simulate_into(&p.assembly, terrain.as_ref(), &s.run_config(), &mut kept).unwrap();
            let (streamed, oracle) = (kept.meter.finish().unwrap(), whole(&kept));
            assert!(streamed.cycles > 500, "{}", streamed.cycles);
            for (a, b) in streamed.poincare_change.iter().zip(&oracle.poincare_change) {
                assert!((a - b).abs() <= 1e-12 * b.abs(), "{contact:?}: {a} vs {b}");
            }
            let same = CompactionReport { poincare_change: oracle.poincare_change, ..streamed.clone() };
            assert_eq!(same, oracle, "{contact:?}");
        }
    }
}
