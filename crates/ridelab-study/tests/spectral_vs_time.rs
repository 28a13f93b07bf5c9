//! The spectral method against time integration on a linear quarter car
//! (where it is exact in the long-run limit), within the time-domain
//! estimate's statistical error, which is derived from the spectral PSD
//! itself: for a Gaussian record of length T the variance estimate has
//! relative standard deviation `sqrt(2*integral(S^2 df)/T)/integral(S df)`,
//! and the r.m.s. half of it.

use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_study::spectral::spectral_response;
use ridelab_terrain::{Band, Coherence, Roughness, TerrainSpec};
use std::path::Path;

const QUARTER_CAR: &str = r#"
[vehicle]
name = "quarter car"

[[body]]
name = "sprung"
mass_kg = 250.0
dofs = { z = "z_s" }

[[body]]
name = "wheel"
mass_kg = 35.0
dofs = { z = "z_u" }

[[connection]]
name = "suspension"
upper = { body = "sprung" }
lower = { body = "wheel" }
element = { kind = "kelvin_voigt", stiffness_n_per_m = 16000.0, damping_n_s_per_m = 1500.0 }

[[connection]]
name = "tyre"
upper = { body = "wheel" }
lower = { track = "left", x_m = 0.0 }
element = { kind = "kelvin_voigt", stiffness_n_per_m = 160000.0, damping_n_s_per_m = 100.0 }

[[response]]
name = "body_heave"
dof = "z_s"
weighting = "Wk"
"#;

#[test]
fn spectral_rms_equals_long_time_domain_runs() {
    let v = VehicleFile::from_toml_str(QUARTER_CAR, Path::new("qc.toml")).unwrap();
    let asm = Assembly::new(&v, None, Path::new("qc.toml")).unwrap();
    let speed = 10.0;
    let mut terrain = TerrainSpec {
        roughness: Roughness::PowerLaw { gd_n0_m3: 256e-6, waviness: 2.0 },
        band: Band { n_min: 0.05, n_max: 4.0 },
        coherence: Coherence::Independent,
        seed: 11,
        spacing_m: 0.05,
        scale: 1.0,
    };
    let spec = spectral_response(&v, &asm, &terrain, speed, 3000, Default::default()).unwrap();
    let r = &spec.responses["body_heave"];
    // Statistical error of a T-second estimate, from the spectral PSD.
    let f = &spec.frequency_hz;
    let integral = |g: &dyn Fn(usize) -> f64| -> f64 {
        f.windows(2).enumerate().map(|(k, w)| 0.5 * (g(k) + g(k + 1)) * (w[1] - w[0])).sum()
    };
    let var = integral(&|k| r.psd[k]);
    let var2 = integral(&|k| r.psd[k] * r.psd[k]);
    let (duration, settle) = (205.0, 5.0);
    let t = duration - settle;
    let seeds = 3;
    let rel_sd_rms = 0.5 * (2.0 * var2 / t).sqrt() / var / (seeds as f64).sqrt();
    let mut mean_rms = 0.0;
    for s in 0..seeds {
        terrain.seed = 11 + s;
        let profile = ridelab_terrain::generate(&terrain, 0.0, speed * duration + 1.0).unwrap();
        let cfg = RunConfig {
            duration_s: duration,
            speed_m_per_s: speed,
            sample_rate_hz: 256.0,
            ..Default::default()
        };
        let out = simulate(&asm, Some(&profile), &cfg).unwrap();
        let start = out.time_s.iter().position(|&x| x >= settle).unwrap();
        let a = &out.series[0].acceleration[start..];
        mean_rms += (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt() / seeds as f64;
    }
    let rel = (mean_rms - r.rms) / r.rms;
    assert!(rel_sd_rms < 0.03, "the test would be too weak: sd {rel_sd_rms}");
    assert!(
        rel.abs() < 4.0 * rel_sd_rms,
        "time {mean_rms}, spectral {}, rel {rel:+.4} vs 4 sd = {:.4}",
        r.rms,
        4.0 * rel_sd_rms
    );
    eprintln!("time-domain {mean_rms:.5}, spectral {:.5}, rel {rel:+.4}, 1 sd {rel_sd_rms:.4}", r.rms);
}
