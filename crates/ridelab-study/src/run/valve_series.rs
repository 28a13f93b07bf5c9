//! The valves' c(t) and command over a window of a controlled run, for the
//! figure of c(t) (`simulate --out`, `compare --out`; docs/control.md,
//! "Figures"). Only the window's samples are kept, so the memory does not
//! grow with the duration.

use ridelab_model::assembly::Inputs;
use ridelab_model::{Assembly, RunError, SampleSink};
use ridelab_report::{write_figure, Figure, FigureKind, LinePlot, PlotGrid, ReportError, Scale, Series};
use std::collections::BTreeMap;
use std::path::Path;

/// Length of the window of the c(t) figure, s (from the settle time).
pub const VALVE_WINDOW_S: f64 = 2.0;

/// One valve's window: times (s), valve state c and command, in the
/// controlled parameter's unit `unit`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ValveSeries {
    /// The controlled parameter's unit.
    pub unit: String,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// The valve state c.
    pub c: Vec<f64>,
    /// The law's command.
    pub command: Vec<f64>,
}

/// A sink that keeps each valve's c and command for `t0 <= t <= t1`.
pub struct ValveRecorder<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
    window_s: (f64, f64),
    commands: Vec<(f64, u64)>,
    series: Vec<ValveSeries>,
}

impl<'a> ValveRecorder<'a> {
    /// A recorder of `asm`'s valves over `window_s` on `terrain` at
    /// `speed_m_per_s`; None for a vehicle without a controller.
    pub fn new(
        asm: &'a Assembly,
        terrain: Option<&'a ridelab_terrain::Terrain>,
        speed_m_per_s: f64,
        window_s: (f64, f64),
    ) -> Option<Self> {
        (!asm.controllers.is_empty()).then(|| Self {
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            window_s,
            commands: vec![(0.0, 0); asm.controllers.len()],
            series: asm
                .controllers
                .iter()
                .map(|c| ValveSeries { unit: c.parameter.unit().into(), ..Default::default() })
                .collect(),
        })
    }

    /// The windows, by valve (`controller/connection`).
    pub fn finish(self) -> BTreeMap<String, ValveSeries> {
        self.asm.controllers.iter().map(|c| c.name.clone()).zip(self.series).collect()
    }
}

impl SampleSink for ValveRecorder<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        let (t0, t1) = self.window_s;
        if t_s < t0 || t_s > t1 {
            return Ok(());
        }
        let n = self.asm.n_dof();
        self.asm.valve_commands(t_s, y, dy, &self.inputs, &mut self.commands);
        for ((ctl, s), &(cmd, _)) in self.asm.controllers.iter().zip(&mut self.series).zip(&self.commands) {
            s.time_s.push(t_s);
            s.c.push(y[2 * n + ctl.state]);
            s.command.push(cmd);
        }
        Ok(())
    }
}

/// Writes `valves.svg` and `valves.png` into `dir`: one panel per valve,
/// c(t) and the command of each row of `rows` (row label -> its valves;
/// a row without valves, such as passive, is left out). None where no row
/// has a valve.
pub fn write_valve_figure(
    rows: &[(String, &BTreeMap<String, ValveSeries>)],
    dir: &Path,
) -> Result<Option<ridelab_report::WrittenFigure>, ReportError> {
    let mut valves: Vec<(&String, &str)> = Vec::new();
    for (_, vs) in rows {
        for (name, s) in vs.iter() {
            if !valves.iter().any(|(n, _)| *n == name) {
                valves.push((name, &s.unit));
            }
        }
    }
    if valves.is_empty() {
        return Ok(None);
    }
    let label =
        |row: &str, what: &str| if rows.len() == 1 { what.to_string() } else { format!("{row} {what}") };
    let mut window = (f64::INFINITY, f64::NEG_INFINITY);
    let panels = valves
        .iter()
        .map(|(name, unit)| {
            let mut series = Vec::new();
            for (row, vs) in rows {
                let Some(s) = vs.get(*name) else { continue };
                if let (Some(a), Some(b)) = (s.time_s.first(), s.time_s.last()) {
                    window = (window.0.min(*a), window.1.max(*b));
                }
                series.push(Series::new(label(row, "c"), s.time_s.clone(), s.c.clone()));
                series.push(Series::new(label(row, "command"), s.time_s.clone(), s.command.clone()));
            }
            LinePlot {
                title: (*name).clone(),
                x_label: "Time (s)".into(),
                y_label: format!("c ({unit})"),
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                x_range: None,
                series,
            }
        })
        .collect();
    let (t0, t1) = window;
    let title = format!("Valve state c(t) and command, {t0:.1}-{t1:.1} s");
    let fig = Figure { file_stem: "valves".into(), kind: FigureKind::Grid(PlotGrid::column(title, panels)) };
    write_figure(&fig, dir).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_model::test_support::QuarterCar;

    #[test]
    fn the_recorder_keeps_the_window_only_and_the_figure_is_written() {
        let asm = QuarterCar::default().with_skyhook(200.0, 3000.0, 0.01).controlled_assembly().unwrap();
        let config = ridelab_model::RunConfig {
            duration_s: 4.0,
            speed_m_per_s: 0.0,
            sample_rate_hz: 256.0,
            initial_velocity_perturbation: 0.3,
            ..Default::default()
        };
        let mut rec = ValveRecorder::new(&asm, None, 0.0, (1.0, 1.0 + VALVE_WINDOW_S)).unwrap();
        ridelab_model::simulate_into(&asm, None, &config, &mut rec).unwrap();
        let valves = rec.finish();
        let s = &valves["suspension/suspension"];
        assert_eq!(s.time_s.len(), 2 * 256 + 1);
        assert!(s.time_s[0] >= 1.0 && *s.time_s.last().unwrap() <= 3.0);
        assert!(s.command.iter().all(|&c| c == 200.0 || c == 3000.0));
        assert!(
            s.command.contains(&3000.0) && s.command.contains(&200.0),
            "the valve switches in the window"
        );
        // The valve state between the limits (to the integrator's tolerance).
        let (lo, hi) = s.c.iter().fold((f64::MAX, f64::MIN), |(l, h), &c| (l.min(c), h.max(c)));
        assert!(lo > 200.0 - 1.0 && hi < 3000.0 + 1.0 && hi - lo > 1000.0, "c in {lo}..{hi}");
        let dir = std::env::temp_dir().join(format!("ridelab-valves-{}", std::process::id()));
        let fig = write_valve_figure(&[("on".into(), &valves)], &dir).unwrap().unwrap();
        assert!(fig.svg_path.exists() && fig.png_path.exists());
        assert!(fig.svg.contains("suspension/suspension"));
        std::fs::remove_dir_all(&dir).unwrap();
        // No valve, no figure.
        assert!(write_valve_figure(&[("passive".into(), &BTreeMap::new())], &dir).unwrap().is_none());
    }
}
