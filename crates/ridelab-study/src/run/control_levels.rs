//! The `control` block of a run: what each valve of a controlled vehicle
//! did over the statistics window (`simulate --json`, docs/control.md).
//! Computed online from the samples ([`ControlMeter`], a `SampleSink`;
//! memory independent of the duration).

use ridelab_model::assembly::Inputs;
use ridelab_model::{Assembly, RunError, SampleSink};
use serde::{Deserialize, Serialize};

/// One valve's record over `[settle, T]`. `c_*` values are in the
/// controlled parameter's unit, `c_unit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlLevel {
    /// The controller's name in the vehicle file.
    pub controller: String,
    /// The controlled connection.
    pub connection: String,
    /// The law's `kind`.
    pub law: String,
    /// The controlled parameter's key.
    pub parameter: String,
    /// The unit of every `c_*` value.
    pub c_unit: String,
    /// Lower limit.
    pub c_min: f64,
    /// Upper limit.
    pub c_max: f64,
    /// The element's own (passive) value.
    pub c_passive: f64,
    /// Share of the samples at which the command is c_max, 0..1.
    pub fraction_at_c_max: f64,
    /// Mean of the valve state c.
    pub c_mean: f64,
    /// r.m.s. of the valve state c.
    pub c_rms: f64,
    /// Energy the controlled damping term dissipates, J:
    /// `int c(t) |delta'|^(p+1) dt` (trapezoid rule over the samples).
    pub dissipated_energy_j: f64,
    /// That energy over the window's length, W.
    pub mean_power_w: f64,
    /// Changes of the law's switching state per second, 1/s (0 for a
    /// continuous law): counted between consecutive samples, so at most one
    /// per sample interval.
    pub switches_per_s: f64,
}

/// Running sums of one valve.
#[derive(Debug, Clone, Default)]
struct Sums {
    samples: u64,
    at_max: u64,
    c: f64,
    c2: f64,
    energy_j: f64,
    last_power_w: Option<f64>,
    last_bits: Option<u64>,
    switches: u64,
}

/// The sink behind the `control` block.
pub struct ControlMeter<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
    settle_s: f64,
    first_s: Option<f64>,
    last_s: f64,
    commands: Vec<(f64, u64)>,
    sums: Vec<Sums>,
}

impl<'a> ControlMeter<'a> {
    /// A meter of `asm`'s valves on `terrain` at `speed` from `settle_s`;
    /// None for a vehicle without a controller.
    pub fn new(
        asm: &'a Assembly,
        terrain: Option<&'a ridelab_terrain::Terrain>,
        speed_m_per_s: f64,
        settle_s: f64,
    ) -> Option<Self> {
        (!asm.controllers.is_empty()).then(|| Self {
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            settle_s,
            first_s: None,
            last_s: 0.0,
            commands: vec![(0.0, 0); asm.controllers.len()],
            sums: vec![Sums::default(); asm.controllers.len()],
        })
    }

    /// The record of each valve, by `controller/connection`.
    pub fn finish(&self) -> std::collections::BTreeMap<String, ControlLevel> {
        let span = self.first_s.map_or(0.0, |t0| self.last_s - t0);
        let per_s = |x: f64| if span > 0.0 { x / span } else { 0.0 };
        self.asm
            .controllers
            .iter()
            .zip(&self.sums)
            .map(|(ctl, s)| {
                let n = s.samples.max(1) as f64;
                let law = serde_json::to_value(ctl.law).ok();
                let kind = law.as_ref().and_then(|v| v["kind"].as_str()).unwrap_or_default().to_string();
                let level = ControlLevel {
                    controller: ctl.controller.clone(),
                    connection: self.asm.connections[ctl.connection].name.clone(),
                    law: kind,
                    parameter: ctl.parameter.key().into(),
                    c_unit: ctl.parameter.unit().into(),
                    c_min: ctl.c_min,
                    c_max: ctl.c_max,
                    c_passive: ctl.passive,
                    fraction_at_c_max: s.at_max as f64 / n,
                    c_mean: s.c / n,
                    c_rms: (s.c2 / n).sqrt(),
                    dissipated_energy_j: s.energy_j,
                    mean_power_w: per_s(s.energy_j),
                    switches_per_s: per_s(s.switches as f64),
                };
                (ctl.name.clone(), level)
            })
            .collect()
    }
}

impl SampleSink for ControlMeter<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        if t_s < self.settle_s {
            return Ok(());
        }
        let dt = t_s - self.last_s;
        self.first_s.get_or_insert(t_s);
        self.last_s = t_s;
        let n = self.asm.n_dof();
        self.asm.valve_commands(t_s, y, dy, &self.inputs, &mut self.commands);
        for ((ctl, s), &(cmd, bits)) in self.asm.controllers.iter().zip(&mut self.sums).zip(&self.commands) {
            let c = y[2 * n + ctl.state];
            let k = self.asm.connection_kinematics(ctl.connection, t_s, y, &self.inputs);
            let power = c * ctl.parameter.force_derivative(&k) * k.delta_dot();
            if let Some(p0) = s.last_power_w {
                s.energy_j += 0.5 * (p0 + power) * dt;
            }
            s.last_power_w = Some(power);
            if s.last_bits.is_some_and(|b| b != bits) {
                s.switches += 1;
            }
            s.last_bits = Some(bits);
            s.samples += 1;
            s.at_max += u64::from(cmd >= ctl.c_max);
            s.c += c;
            s.c2 += c * c;
        }
        Ok(())
    }
}
