//! The spectral method against time integration on a linear quarter car
//! (where it is exact in the long-run limit), within the time-domain
//! estimate's statistical error, which is derived from the spectral PSD
//! itself: for a Gaussian record of length T the variance estimate has
//! relative standard deviation `sqrt(2*integral(S^2 df)/T)/integral(S df)`,
//! and the r.m.s. half of it.

use ridelab_model::elements::Linearisation;
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_study::spectral::spectral_response;
use ridelab_terrain::{Band, Coherence, Roughness, TerrainSpec};

/// The shared quarter car (`ridelab_model::test_support`), damped
/// (1500 N s/m suspension, 100 N s/m tyre), with its body's heave weighted Wk.
fn quarter_car() -> QuarterCar {
    QuarterCar::new(250.0, 35.0, 16000.0, 1500.0, 160000.0, 100.0).with_toml(
        r#"
[[response]]
name = "body_heave"
dof = "z_s"
weighting = "Wk"
"#,
    )
}

#[test]
fn spectral_rms_equals_long_time_domain_runs() {
    let qc = quarter_car();
    let (v, asm) = (qc.vehicle().unwrap(), qc.assembly().unwrap());
    let speed = 10.0;
    let mut terrain = TerrainSpec {
        roughness: Roughness::PowerLaw { gd_n0_m3: 256e-6, waviness: 2.0 },
        band: Band { n_min: 0.05, n_max: 4.0 },
        coherence: Coherence::Independent,
        seed: 11,
        spacing_m: 0.05,
        scale: 1.0,
    };
    let spec = spectral_response(&v, &asm, &terrain, speed, 3000, Linearisation::Tangent).unwrap();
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
        let profile = ridelab_terrain::Terrain::from(
            ridelab_terrain::generate(&terrain, 0.0, speed * duration + 1.0).unwrap(),
        );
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

// ---------------------------------------------------------------------------
// The preset (`tri`) on its random terrain: PSD shape band by band.

use ridelab_model::presets::by_name;
use ridelab_signal::{third_octave_bands, welch, WelchOptions};

/// Power of a PSD given on an increasing grid `f` in `[lo, hi]` (trapezoid,
/// the grid refined by linear interpolation at the edges), unit^2.
fn band_power(f: &[f64], s: &[f64], lo: f64, hi: f64) -> f64 {
    let at = |x: f64| -> f64 {
        let k = f.partition_point(|&v| v < x);
        if k == 0 || k >= f.len() {
            return 0.0;
        }
        let t = (x - f[k - 1]) / (f[k] - f[k - 1]);
        s[k - 1] + t * (s[k] - s[k - 1])
    };
    let mut xs = vec![lo];
    xs.extend(f.iter().copied().filter(|&x| x > lo && x < hi));
    xs.push(hi);
    xs.windows(2).map(|w| 0.5 * (at(w[0]) + at(w[1])) * (w[1] - w[0])).sum()
}

/// One preset run and its spectral counterpart at roughness `scale`:
/// per response, the one-third-octave bands -3..=16 (0.5-40 Hz) as
/// (centre Hz, time-domain power, spectral power, one standard deviation of
/// the time-domain estimate), all unit^2.
/// Also, per response, (time-domain weighted r.m.s., spectral weighted
/// r.m.s., one standard deviation of the time-domain weighted r.m.s.).
type Bands = Vec<(String, Vec<(f64, f64, f64, f64)>, (f64, f64, f64))>;

fn preset_bands(scale: f64, duration: f64, settle: f64, seed: u64) -> Bands {
    let v = by_name("jiao2020").unwrap();
    let asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let speed = 0.83;
    let terrain = TerrainSpec { scale, seed, ..v.default_terrain() };
    let spec = spectral_response(&v, &asm, &terrain, speed, 4000, Linearisation::Tangent).unwrap();
    let (lo, hi) = asm.terrain_range_m(speed, duration).unwrap();
    let profile = ridelab_terrain::Terrain::from(ridelab_terrain::generate(&terrain, lo, hi).unwrap());
    let fs = 256.0;
    let dofs: Vec<usize> = v.responses.iter().map(|r| asm.dof_index(&r.dof).unwrap()).collect();
    let cfg = RunConfig {
        duration_s: duration,
        speed_m_per_s: speed,
        sample_rate_hz: fs,
        record_dofs: Some(dofs.clone()),
        ..Default::default()
    };
    let out = simulate(&asm, Some(&profile), &cfg).unwrap();
    let reports =
        ridelab_study::evaluate_responses(&asm, &v.responses, &out, settle, fs, &Default::default()).unwrap();
    let start = out.time_s.iter().position(|&t| t >= settle).unwrap();
    let t_rec = duration - settle;
    // 16 s Hann segments, 50 % overlap: 1/16 Hz bins, two or more per band at 0.5 Hz.
    let opts = WelchOptions { segment_length: (16.0 * fs) as usize, ..Default::default() };
    let mut result = Vec::new();
    for (r, &d) in v.responses.iter().zip(&dofs) {
        let a = &out.dof(d).unwrap().acceleration[start..];
        let psd = welch(a, fs, &opts).unwrap();
        let sr = &spec.responses[&r.name];
        let bands = third_octave_bands(&psd, -3, 16)
            .into_iter()
            .map(|b| {
                let cont = band_power(&spec.frequency_hz, &sr.psd, b.lower_hz, b.upper_hz);
                let cont2: Vec<f64> = sr.psd.iter().map(|x| x * x).collect();
                let var = band_power(&spec.frequency_hz, &cont2, b.lower_hz, b.upper_hz) / t_rec;
                // The eccentric line (35 Hz) is deterministic: no statistical error.
                let line =
                    if (b.lower_hz..b.upper_hz).contains(&35.0) { sr.eccentric_rms.powi(2) } else { 0.0 };
                (b.centre_hz, b.rms * b.rms, cont + line, var.sqrt())
            })
            .collect();
        // Weighted r.m.s.: the variance estimate of the continuous part has
        // sd sqrt(integral (|W|^2 S)^2 df / T); the line has none; the r.m.s.
        // has half the relative sd of the variance.
        let wt: ridelab_comfort::Weighting = r.weighting.as_deref().unwrap().parse().unwrap();
        let f = &spec.frequency_hz;
        let ws: Vec<f64> = f.iter().zip(&sr.psd).map(|(&x, &p)| wt.magnitude(x).powi(2) * p).collect();
        let ws2: Vec<f64> = ws.iter().map(|x| x * x).collect();
        let var_cont = band_power(f, &ws, f[0], f[f.len() - 1]);
        let sd_var = (band_power(f, &ws2, f[0], f[f.len() - 1]) / t_rec).sqrt();
        let w_spec = sr.weighted_rms.unwrap();
        let sd_rms = 0.5 * sd_var / w_spec;
        debug_assert!(var_cont <= w_spec * w_spec * (1.0 + 1e-9));
        let w_time = reports[&r.name].weighted_rms.unwrap();
        result.push((r.name.clone(), bands, (w_time, w_spec, sd_rms)));
    }
    result
}

/// For the preset with `tri` mounts on its random terrain at the calibrated
/// roughness scale 0.14266 (where the model is close to linear: the tyres
/// keep contact), one 65 s run (statistics from 5 s, T = 60 s) against the
/// spectral method, one-third-octave band by band over 0.5-40 Hz, for the
/// three responses' accelerations:
/// - inside the terrain's temporal band (up to n_max*v = 8.3 Hz) the
///   time-domain band power P_t must equal the spectral one P_s within 4
///   standard deviations of the estimate. The standard deviation is the
///   time-bandwidth result for a Gaussian record, `sd = sqrt(integral over
///   the band of S^2 df / T)` with S the spectral PSD (1/sqrt(B*T) for a
///   flat band); the Welch estimate used here (16 s Hann segments, 50 %
///   overlap: about 6 segments, 9K/11 effective averages with 1.5-bin noise
///   bandwidth) has an effective record length within 15 % of T, so the
///   bound holds with margin. The bands are not independent (one terrain
///   drives all), so 4 sd rather than a multiplicity correction;
/// - the band holding the drum's 35 Hz line is deterministic: P_t equals
///   P_s within 1e-3 relative (the line is 7 bins inside the band edge, so the
///   Hann window's leakage out of the band is below 1e-6);
/// - the weighted r.m.s. (the issue's three responses) within 4 standard
///   deviations of the time-domain estimate, `sd = sqrt(integral
///   (|W|^2 S)^2 df / T)/(2*a_w)` (the line contributes no error); about
///   6-9 % of a_w for this record (a weak check alone; `docs/accuracy.md` has
///   the 8-seed comparison within one standard error);
/// - the other bands above 8.3 Hz, where the linear model has no input,
///   must hold less than 1e-5 of the response's variance in the time domain
///   (what the nonlinear model adds there: Bekker n = 1.01, intermodulation).
///
/// Run time: one 65 s run, about 10 s in the debug profile on the project's
/// machine; the test runs in CI (not ignored).
#[test]
fn preset_psd_agrees_band_by_band_at_the_calibrated_scale() {
    let (duration, settle) = (65.0, 5.0);
    let f_terrain = 10.0 * 0.83; // n_max*v, Hz
    for (name, bands, (w_time, w_spec, w_sd)) in preset_bands(0.14266, duration, settle, 1) {
        // Weighted r.m.s. within 4 standard deviations of the time-domain estimate.
        let z = (w_time - w_spec) / w_sd;
        assert!(
            z.abs() < 4.0,
            "{name}: weighted r.m.s. time {w_time} spectral {w_spec}, sd {w_sd}, z {z:+.2}"
        );
        eprintln!("{name}: weighted r.m.s. time {w_time:.4} spectral {w_spec:.4} (sd {w_sd:.4}, z {z:+.2})");
        let total: f64 = bands.iter().map(|b| b.2).sum();
        let mut worst_z = 0.0f64;
        for &(f, t, s, sd) in &bands {
            let upper = f * 10f64.powf(0.05);
            let lower = f * 10f64.powf(-0.05);
            if (lower..upper).contains(&35.0) {
                let rel = (t - s) / s;
                assert!(
                    rel.abs() < 1e-3,
                    "{name} {f:.2} Hz (drum line): time {t:e} spectral {s:e} rel {rel:e}"
                );
            } else if upper <= f_terrain * 1.2 {
                let z = (t - s) / sd;
                worst_z = worst_z.max(z.abs());
                assert!(
                    z.abs() < 4.0,
                    "{name} {f:.2} Hz: time {t:e} spectral {s:e}, z = {z:+.2} (sd {sd:e})"
                );
            } else {
                assert!(
                    s == 0.0 && t < 1e-5 * total,
                    "{name} {f:.2} Hz: time {t:e}, spectral {s:e}, total {total:e}"
                );
            }
        }
        eprintln!("{name}: largest |z| over the terrain bands {worst_z:.2}");
    }
}

/// The scale-1 pitch gap (spectral 16 % low), investigated: for each seed,
/// a 140 s run (statistics from 20 s) gives the time-domain weighted r.m.s.,
/// each element's response level, and (from a second integration that
/// evaluates every element force at the samples) the fraction of time each
/// Bekker tyre carries no load and each drum-soil half would pull (its
/// bilateral force negative); the spectral method is evaluated with the
/// tangent and with the contacts linearised statistically at the run's
/// levels. Prints a table; results are recorded in `docs/accuracy.md`.
#[test]
#[ignore = "investigation (prints a table): cargo test --release -p ridelab-study --test spectral_vs_time -- --ignored"]
fn scale_1_contact_loss_and_statistical_contacts() {
    use ridelab_model::assembly::Inputs;
    use ridelab_model::elements::{Element, Linearisations};
    use ridelab_model::equilibrium::static_equilibrium;
    use ridelab_model::solver::{integrate, Dopri5Options};
    use ridelab_study::element_levels::element_levels;
    let scale: f64 = std::env::var("RIDELAB_SCALE").ok().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let v = by_name("jiao2020").unwrap();
    let mut asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    // RIDELAB_TYRE=linear|unilateral: each Bekker tyre replaced by the same
    // topology with a linear soil spring (the elastoplastic element: soil
    // spring k_sp = the Bekker tangent at the static sinkage, in series with
    // the tyre's Kelvin-Voigt k_t, c_t), bilateral or unilateral. Same
    // tangent Jacobian, so the same spectral result.
    if let Ok(mode) = std::env::var("RIDELAB_TYRE") {
        let flat = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
        let eq = static_equilibrium(&asm, &flat).unwrap().state;
        let n2 = 2 * asm.n_dof();
        for c in &mut asm.connections {
            if let Element::BekkerTyre(t) = c.element {
                let sinkage = -eq[n2 + c.state_offset];
                c.element = Element::ElastoplasticSoil(ridelab_model::elements::ElastoplasticSoil {
                    plastic_stiffness_n_per_m: t.soil_stiffness(sinkage),
                    elastic_stiffness_n_per_m: t.tyre_stiffness_n_per_m,
                    elastic_damping_n_s_per_m: t.tyre_damping_n_s_per_m,
                    unilateral: mode == "unilateral",
                });
            }
        }
        eprintln!("tyres replaced: linear soil spring, {mode}");
    }
    let (speed, duration, settle, fs) = (0.83, 140.0, 20.0, 512.0);
    let names: Vec<String> = v.responses.iter().map(|r| r.name.clone()).collect();
    let mut time = vec![Vec::new(); 3];
    let (mut tangent, mut stat) = (vec![0.0; 3], vec![0.0; 3]);
    let seeds = 4u64;
    for seed in 1..=seeds {
        let terrain = TerrainSpec { scale, seed, ..v.default_terrain() };
        let (lo, hi) = asm.terrain_range_m(speed, duration).unwrap();
        let profile = ridelab_terrain::Terrain::from(ridelab_terrain::generate(&terrain, lo, hi).unwrap());
        let cfg = RunConfig {
            duration_s: duration,
            speed_m_per_s: speed,
            sample_rate_hz: fs,
            ..Default::default()
        };
        let out = simulate(&asm, Some(&profile), &cfg).unwrap();
        let rep =
            ridelab_study::evaluate_responses(&asm, &v.responses, &out, settle, fs, &Default::default())
                .unwrap();
        let levels = element_levels(&asm, &out, Some(&profile), speed, settle).unwrap();
        // Exact zero-force fractions from the full state.
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: speed, loads_on: true };
        let mut y = static_equilibrium(&asm, &inp).unwrap().state;
        let mut zero = vec![0usize; asm.connections.len()];
        let mut count = 0usize;
        integrate(
            &ridelab_model::AssemblyOde { asm: &asm, inputs: inp },
            0.0,
            &mut y,
            duration,
            1.0 / fs,
            &Dopri5Options::default(),
            |t, ys| {
                if t >= settle {
                    count += 1;
                    for (ci, f) in asm.connection_forces(t, ys, &inp).iter().enumerate() {
                        if *f <= 0.0 {
                            zero[ci] += 1;
                        }
                    }
                }
                Ok(())
            },
        )
        .unwrap();
        let mut lins = Vec::new();
        for c in &asm.connections {
            let l = levels.iter().find(|l| l.connection == c.name);
            lins.push(match (&c.element, l) {
                (Element::BekkerTyre(_) | Element::ElastoplasticSoil(_), Some(l))
                    if l.contact_probability_gaussian.is_some() =>
                {
                    Linearisation::Gaussian {
                        velocity_rms_m_per_s: l.velocity_rms_m_per_s,
                        contact_probability: l.contact_probability_gaussian.unwrap(),
                    }
                }
                _ => Linearisation::Tangent,
            });
        }
        let sp_t = spectral_response(&v, &asm, &terrain, speed, 4000, Linearisation::Tangent).unwrap();
        let sp_s =
            spectral_response(&v, &asm, &terrain, speed, 4000, Linearisations::PerConnection(lins)).unwrap();
        for (k, n) in names.iter().enumerate() {
            time[k].push(rep[n].weighted_rms.unwrap());
            tangent[k] = sp_t.responses[n].weighted_rms.unwrap();
            stat[k] = sp_s.responses[n].weighted_rms.unwrap();
        }
        eprintln!("seed {seed} (scale {scale}):");
        for (ci, c) in asm.connections.iter().enumerate() {
            let frac = zero[ci] as f64 / count as f64;
            if let Some(l) = levels.iter().find(|l| l.connection == c.name) {
                if matches!(c.element, Element::BekkerTyre(_) | Element::ElastoplasticSoil(_)) {
                    eprintln!(
                        "  {:<30} force <= 0 {:6.2} %  delta<=0 {:6.2} %  Phi(mu/sd) {:.4}  mu {:.4} m sd {:.4} m",
                        c.name,
                        100.0 * frac,
                        100.0 * l.open_fraction.unwrap_or(f64::NAN),
                        l.contact_probability_gaussian.unwrap_or(f64::NAN),
                        l.compression_mean_m,
                        l.compression_std_m
                    );
                }
            }
        }
    }
    for (k, n) in names.iter().enumerate() {
        let m = time[k].iter().sum::<f64>() / seeds as f64;
        let sd = (time[k].iter().map(|x| (x - m).powi(2)).sum::<f64>() / (seeds as f64 - 1.0)).sqrt();
        eprintln!(
            "{n:<12} time {m:.4} +/- {:.4} (s.e., {seeds} seeds)  spectral tangent {:.4} ({:+.1} %)  statistical contacts {:.4} ({:+.1} %)",
            sd / (seeds as f64).sqrt(),
            tangent[k],
            100.0 * (tangent[k] / m - 1.0),
            stat[k],
            100.0 * (stat[k] / m - 1.0)
        );
    }
}
