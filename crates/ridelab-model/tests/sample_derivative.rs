//! The rate `y'` handed with each sample of an exponential run is the
//! right-hand side at the sampled state: the integrator forms it as
//! `A_b z + N_b` (the step's own end value of `N_b`, or one evaluation
//! inside a step), and the model adds back the ground-damper shift. Checked
//! against `Assembly::rhs` at every sample, on the preset (contacts that
//! switch branches, the eccentric) and on a damper to the ground.

use ridelab_model::assembly::Inputs;
use ridelab_model::presets::by_name;
use ridelab_model::run::{simulate_into, SampleSink};
use ridelab_model::{Assembly, RunConfig, RunError, VehicleFile};
use ridelab_terrain::Profile;
use std::path::Path;

/// Compares each sample's `dy` with `Assembly::rhs` there.
struct Check<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
    rhs: Vec<f64>,
    /// Largest |dy - f| per row, relative to the row's largest |f|.
    worst: Vec<(f64, f64)>,
    samples: usize,
}

impl<'a> Check<'a> {
    fn new(asm: &'a Assembly, terrain: Option<&'a ridelab_terrain::Terrain>, speed_m_per_s: f64) -> Self {
        Self {
            asm,
            inputs: Inputs { terrain, speed_m_per_s, loads_on: true },
            rhs: vec![0.0; asm.n_state()],
            worst: vec![(0.0, 0.0); asm.n_state()],
            samples: 0,
        }
    }

    fn largest_relative_error(&self) -> (usize, f64) {
        self.worst
            .iter()
            .enumerate()
            .map(|(i, &(err, scale))| (i, if scale > 0.0 { err / scale } else { err }))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
    }
}

impl SampleSink for Check<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.asm.rhs(t_s, y, &mut self.rhs, &self.inputs);
        for ((w, a), b) in self.worst.iter_mut().zip(dy).zip(&self.rhs) {
            w.0 = w.0.max((a - b).abs());
            w.1 = w.1.max(b.abs());
        }
        self.samples += 1;
        Ok(())
    }
}

#[test]
fn preset_sample_rates_equal_the_right_hand_side() {
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    for mount in ["tri", "hpi"] {
        let asm = Assembly::new(&v, Some(mount), &label).unwrap();
        let cfg = RunConfig { duration_s: 4.0, ..Default::default() };
        let (lo, hi) = asm.terrain_range_m(cfg.speed_m_per_s, cfg.duration_s).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let mut check = Check::new(&asm, Some(&profile), cfg.speed_m_per_s);
        let summary = simulate_into(&asm, Some(&profile), &cfg, &mut check).unwrap();
        assert_eq!(check.samples, 4 * 512 + 1);
        // The run's contacts switched, so several branches gave samples.
        assert!(summary.stats.rejected > 0, "{mount}: no contact switch in the run");
        let (row, err) = check.largest_relative_error();
        // Rounding only: A_b z + N_b and f differ by cancellation in the sum
        // (1.7e-11 of the largest rate measured, on an internal-state row).
        assert!(err < 1e-10, "{mount}: row {} ({}) off by {err:e}", row, asm.state_name(row));
    }
}

#[test]
fn ground_damper_sample_rates_include_the_terrain_rate() {
    let text = r#"
[vehicle]
name = "sdof"

[[body]]
name = "mass"
mass_kg = 100.0
dofs = { z = "z" }

[[connection]]
name = "spring"
upper = { body = "mass" }
lower = { track = "left", x_m = 0.0 }
element = { kind = "kelvin_voigt", stiffness_n_per_m = 1e5, damping_n_s_per_m = 632.0 }
"#;
    let v = VehicleFile::from_toml_str(text, Path::new("sdof.toml")).unwrap();
    let asm = Assembly::new(&v, None, Path::new("sdof.toml")).unwrap();
    let dx = 1.0 / 1800.0;
    let z: Vec<f64> = (0..8000).map(|i| 0.01 * (6.0 * std::f64::consts::PI * i as f64 * dx).sin()).collect();
    let profile = ridelab_terrain::Terrain::from(Profile::uniform(0.0, dx, z.clone(), z).unwrap());
    let cfg = RunConfig { duration_s: 3.0, speed_m_per_s: 1.0, sample_rate_hz: 600.0, ..Default::default() };
    let mut check = Check::new(&asm, Some(&profile), cfg.speed_m_per_s);
    simulate_into(&asm, Some(&profile), &cfg, &mut check).unwrap();
    assert_eq!(check.samples, 3 * 600 + 1);
    let (row, err) = check.largest_relative_error();
    assert!(err < 1e-10, "row {row} off by {err:e}");
}
