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
use ridelab_model::run::SampleSink;
use ridelab_model::vehicle::LoadLaw;
use ridelab_model::{Assembly, RunError};
use ridelab_signal::compaction::{
    ammann_soil_stiffness, compaction_values, CompactionValues, DrumObservation,
};
use ridelab_signal::poincare::{catmull_rom, period_test, std_dev, without_slow_part, PeriodTest};
use ridelab_terrain::Profile;
use serde::{Deserialize, Serialize};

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

/// Online collector of a run's drum signals (a [`SampleSink`]).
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
    acceleration: Vec<f64>,
    compression: Vec<f64>,
    /// Per sample: bit i set when soil element i pushes no load (force at
    /// most 0: lifted if unilateral, in tension if bilateral).
    unloaded: Vec<u64>,
    scratch: Vec<f64>,
    first_t_s: Option<f64>,
}

impl<'a> CompactionMeter<'a> {
    /// A meter for a run of `asm` (from `vehicle_loads`' first rotating
    /// eccentric) at `sample_rate_hz`, or None when the vehicle has no soil
    /// connection or no eccentric.
    pub fn new(
        asm: &'a Assembly,
        loads: &[ridelab_model::vehicle::LoadDef],
        terrain: Option<&'a Profile>,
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
        Some(Self {
            lift_mask,
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            settle_s,
            soil,
            frequency_hz: e.frequency_hz,
            phase_rad: e.phase_rad,
            eccentric_moment_kg_m: e.eccentric_moment_kg_m,
            drum_mass_kg,
            sample_rate_hz,
            acceleration: Vec::new(),
            compression: Vec::new(),
            unloaded: Vec::new(),
            scratch: vec![0.0; asm.n_internal().max(1)],
            first_t_s: None,
        })
    }

    /// The report over the samples seen (None if too short for the harmonics).
    pub fn finish(&self) -> Option<CompactionReport> {
        let fs = self.sample_rate_hz;
        let values = compaction_values(&self.acceleration, fs, Some(self.frequency_hz)).ok()?;
        let n = self.unloaded.len();
        let names = |i: usize| self.asm.connections[self.soil[i]].name.clone();
        let (lift, tension) = (self.lift_mask, !self.lift_mask);
        let share = |i: usize| self.unloaded.iter().filter(|u| *u & (1 << i) != 0).count() as f64 / n as f64;
        let by_element: std::collections::BTreeMap<String, f64> = (0..self.soil.len())
            .map(|i| (names(i), if lift & (1 << i) != 0 { 1.0 - share(i) } else { 1.0 }))
            .collect();
        let contact_fraction = by_element.values().sum::<f64>() / by_element.len() as f64;
        let tension_fraction =
            (0..self.soil.len()).filter(|i| tension & (1 << i) != 0).map(share).sum::<f64>()
                / self.soil.len() as f64;
        // The Poincaré section of the fast compression.
        let fast = without_slow_part(&self.compression, (2.0 * fs / self.frequency_hz).round() as usize);
        let t0 = self.first_t_s?;
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let first_turn = ((w * t0 + self.phase_rad) / (2.0 * std::f64::consts::PI)).ceil();
        let mut points = Vec::new();
        let (mut loss_cycles, mut tension_cycles) = (0, 0);
        let mut j = first_turn;
        loop {
            let t = (2.0 * std::f64::consts::PI * j - self.phase_rad) / w;
            let next = (2.0 * std::f64::consts::PI * (j + 1.0) - self.phase_rad) / w;
            let (k_start, k_end) = (((t - t0) * fs).floor(), ((next - t0) * fs).ceil());
            if k_end as usize + 2 >= n {
                break;
            }
            let x = (t - t0) * fs;
            points.push(catmull_rom(&fast, x));
            let cycle = &self.unloaded[k_start.max(0.0) as usize..k_end as usize];
            loss_cycles += usize::from(cycle.iter().any(|u| *u & lift != 0));
            tension_cycles += usize::from(cycle.iter().any(|u| *u & tension != 0));
            j += 1.0;
        }
        let (amplitude_harmonics, _) =
            ridelab_signal::compaction::harmonics(&self.compression, fs, self.frequency_hz).ok()?;
        let amplitude = amplitude_harmonics.iter().find(|h| h.order == 1.0).map_or(0.0, |h| h.amplitude);
        let PeriodTest { period, change } = period_test(&points, std_dev(&fast));
        let some_lifted = self.unloaded.iter().filter(|u| **u & lift != 0).count();
        let one_lifted = self.unloaded.iter().filter(|u| (**u & lift).count_ones() == 1).count();
        let mode = DrumMode::named(&DrumObservation {
            soil_can_lift: lift != 0,
            lift_seen: some_lifted > 0,
            halves_in_turn: lift.count_ones() >= 2 && 2 * one_lifted > some_lifted,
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
        Some(CompactionReport {
            soil_stiffness_n_per_m: ammann.soil_stiffness_n_per_m,
            soil_can_lift: lift != 0,
            tension_fraction,
            tension_cycles,
            drum_mass_kg: self.drum_mass_kg,
            cmv: values.cmv,
            rmv: values.rmv,
            contact_fraction,
            contact_fraction_by_element: by_element,
            mode,
            contact_loss_cycles: loss_cycles,
            cycles: points.len(),
            poincare_change: change,
            period,
            compression_amplitude_m: amplitude,
            drum_acceleration: values,
            rule: mode_rule(),
        })
    }
}

impl SampleSink for CompactionMeter<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        if t_s < self.settle_s - 1e-9 {
            return Ok(());
        }
        self.first_t_s.get_or_insert(t_s);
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
        self.acceleration.push(acc / m);
        self.compression.push(delta / m);
        self.unloaded.push(unloaded);
        Ok(())
    }
}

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
