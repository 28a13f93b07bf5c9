//! `ridelab simulate`: one vehicle, one terrain, one run.

use super::vehicle_args::VehicleArgs;
use anyhow::Context;
use ridelab_model::Assembly;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `ridelab simulate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    vehicle: VehicleArgs,
    /// Mount kind (a variant of the vehicle's element sets; jiao2020: tri, pi, hi, ahi, hpi).
    #[arg(long, value_name = "KIND")]
    mount: Option<String>,
    #[command(flatten)]
    run: super::run_args::RunArgs,
    /// `time`: integrate in time (exact for the nonlinear model). `spectral`: response
    /// PSDs and r.m.s. from the FRF of the model linearised about equilibrium and the
    /// terrain PSD, no integration (exact for linear elements in the long-run limit).
    #[arg(long, value_enum, default_value_t = Method::Time)]
    method: Method,
    /// With `--method spectral`: linearise the |v|^beta dampers statistically for a
    /// Gaussian relative velocity of this r.m.s., m/s (default: tangent at rest).
    #[arg(long, value_name = "M_PER_S", allow_negative_numbers = true)]
    velocity_rms: Option<f64>,
    /// Write the time series (CSV, units in the header) and summary.json into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// How `simulate` computes the responses.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Time integration of the nonlinear model.
    Time,
    /// Frequency-domain response of the linearised model.
    Spectral,
}

fn run_spectral(args: &Args, vehicle: &ridelab_model::VehicleFile, asm: &Assembly) -> anyhow::Result<()> {
    if args.run.terrain.terrain_csv.is_some() {
        crate::usage!("--method spectral needs a terrain PSD (--terrain ...), not --terrain-csv");
    }
    if args.out.is_some() {
        crate::usage!("--method spectral writes no time series; drop --out");
    }
    let spec = args.run.terrain.spec(&vehicle.default_terrain())?;
    let lin = super::modes::linearisation(args.velocity_rms)?;
    let wall = std::time::Instant::now();
    let r = ridelab_study::spectral::spectral_response(vehicle, asm, &spec, args.run.speed, 4000, lin)?;
    let summary = json!({
        "ridelab_version": env!("CARGO_PKG_VERSION"),
        "vehicle": asm.name,
        "mount": asm.mount.clone().or_else(|| vehicle.mounts.as_ref().map(|m| m.default.clone())),
        "config": {
            "method": "spectral",
            "speed_m_per_s": args.run.speed,
            "linearisation": format!("{lin:?}"),
            "terrain": args.run.terrain.describe(&vehicle.default_terrain()),
            "loads": super::run_args::RunArgs::loads_json(vehicle),
        },
        "responses": r.responses,
        "method": r.method,
        "wall_time_s": wall.elapsed().as_secs_f64(),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "ridelab simulate --method spectral: vehicle {}, mount {}",
            asm.name,
            summary["mount"].as_str().unwrap_or("-")
        );
        println!("  {}", r.method);
        println!(
            "  {:<14} {:>12} {:>12} {:>12} {:>12} {:>10}",
            "response", "rms", "weighted", "terrain rms", "drum rms", "unit"
        );
        for (name, v) in &r.responses {
            println!(
                "  {:<14} {:>12.5} {:>12.5} {:>12.5} {:>12.5} {:>10}",
                name,
                v.rms,
                v.weighted_rms.unwrap_or(f64::NAN),
                v.terrain_rms,
                v.eccentric_rms,
                v.unit
            );
        }
    }
    Ok(())
}

/// Runs `ridelab simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (mut vehicle, label) = args.vehicle.load()?;
    args.run.apply_eccentric(&mut vehicle)?;
    let asm = Assembly::new(&vehicle, args.mount.as_deref(), &label)?;
    args.run.check()?;
    if args.method == Method::Spectral {
        return run_spectral(&args, &vehicle, &asm);
    }
    let default_terrain = vehicle.default_terrain();
    let terrain = match asm.terrain_range_m(args.run.speed, args.run.duration) {
        Some((lo, hi)) => Some(args.run.terrain.build_profile(&default_terrain, lo, hi)?),
        None => None,
    };
    let mut config = args.run.config();
    if args.out.is_none() {
        // Without --out only the named responses are needed: record just their DOFs.
        config.record_dofs = Some(vehicle.responses.iter().filter_map(|r| asm.dof_index(&r.dof)).collect());
    }
    let wall = std::time::Instant::now();
    let out = ridelab_model::simulate(&asm, terrain.as_ref(), &config)?;
    let wall_s = wall.elapsed().as_secs_f64();
    let responses = ridelab_study::evaluate_responses(
        &asm,
        &vehicle.responses,
        &out,
        args.run.settle,
        args.run.sample_rate,
        &Default::default(),
    )?;
    let n = asm.n_dof();
    let mut eq = serde_json::Map::new();
    for i in 0..n {
        eq.insert(asm.dof_names[i].clone(), json!(out.equilibrium.state[i]));
    }
    let internal: serde_json::Map<String, serde_json::Value> = asm
        .state_names
        .iter()
        .enumerate()
        .map(|(j, (s, _))| (s.clone(), json!(out.equilibrium.state[2 * n + j])))
        .collect();
    let (rtol, atol) = (args.run.rtol, args.run.atol);
    let summary = json!({
        "ridelab_version": env!("CARGO_PKG_VERSION"),
        "vehicle": asm.name,
        "mount": asm.mount.clone().or_else(|| vehicle.mounts.as_ref().map(|m| m.default.clone())),
        "config": {
            "duration_s": args.run.duration,
            "speed_m_per_s": args.run.speed,
            "sample_rate_hz": args.run.sample_rate,
            "settle_s": args.run.settle,
            "terrain": args.run.terrain.describe(&default_terrain),
            "loads": super::run_args::RunArgs::loads_json(&vehicle),
        },
        "equilibrium": eq,
        "equilibrium_internal_states": internal,
        "equilibrium_newton_iterations": out.equilibrium.iterations,
        "responses": responses,
        "solver": {
            "method": args.run.integrator_description(),
            "rtol": rtol, "atol": atol,
            "steps": out.stats.steps, "accepted": out.stats.accepted, "rejected": out.stats.rejected,
            "rhs_evaluations": out.stats.rhs_evaluations,
            "wall_time_s": wall_s,
        },
    });
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
        super::output::write_atomic(&dir.join("timeseries.csv"), |w| write_timeseries(w, &asm, &out))?;
        super::output::write_atomic(&dir.join("summary.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, &summary)?;
            Ok(writeln!(w)?)
        })?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_human(&summary);
    }
    Ok(())
}

use std::io::Write;

fn write_timeseries(w: &mut dyn Write, asm: &Assembly, out: &ridelab_model::RunOutput) -> anyhow::Result<()> {
    let unit = |base: &str, suffix: &str| match (base, suffix) {
        ("m", "") => "m".to_string(),
        ("rad", "") => "rad".to_string(),
        (b, "d") => format!("{b}_per_s"),
        (b, _) => format!("{b}_per_s2"),
    };
    let mut header = vec!["time_s".to_string()];
    for s in &out.series {
        let (name, base) = (&asm.dof_names[s.dof], asm.dof_units[s.dof]);
        header.push(format!("{name}_{}", unit(base, "")));
        header.push(format!("{name}_dot_{}", unit(base, "d")));
        header.push(format!("{name}_ddot_{}", unit(base, "dd")));
    }
    writeln!(w, "{}", header.join(","))?;
    for k in 0..out.time_s.len() {
        write!(w, "{}", out.time_s[k])?;
        for s in &out.series {
            write!(w, ",{:e},{:e},{:e}", s.displacement[k], s.velocity[k], s.acceleration[k])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

fn print_human(s: &serde_json::Value) {
    println!(
        "ridelab simulate: vehicle {}, mount {}",
        s["vehicle"].as_str().unwrap_or("?"),
        s["mount"].as_str().unwrap_or("-")
    );
    let c = &s["config"];
    println!(
        "  {} s at {} m/s, terrain {}, sampled at {} Hz, statistics from {} s",
        c["duration_s"],
        c["speed_m_per_s"],
        c["terrain"]["summary"].as_str().unwrap_or("?"),
        c["sample_rate_hz"],
        c["settle_s"]
    );
    println!(
        "  {:<14} {:>8} {:>12} {:>12} {:>9} {:>10}",
        "response", "dof", "rms", "weighted", "weighting", "unit"
    );
    if let Some(r) = s["responses"].as_object() {
        for (name, v) in r {
            println!(
                "  {:<14} {:>8} {:>12.5} {:>12.5} {:>9} {:>10}",
                name,
                v["dof"].as_str().unwrap_or(""),
                v["rms"].as_f64().unwrap_or(f64::NAN),
                v["weighted_rms"].as_f64().unwrap_or(f64::NAN),
                v["weighting"].as_str().unwrap_or("-"),
                v["unit"].as_str().unwrap_or("")
            );
        }
    }
    let sv = &s["solver"];
    println!(
        "  solver: {} steps ({} rejected), {} RHS evaluations, {:.3} s wall",
        sv["steps"],
        sv["rejected"],
        sv["rhs_evaluations"],
        sv["wall_time_s"].as_f64().unwrap_or(0.0)
    );
}
