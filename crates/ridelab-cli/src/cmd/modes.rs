//! `ridelab modes`: natural frequencies, damping ratios, mode shapes and
//! energy shares of the vehicle linearised about its static equilibrium
//! (flat ground, eccentric off).
//!
//! The amplitude-dependent elements are linearised by their tangent at rest
//! (default), statistically at one velocity r.m.s. (`--velocity-rms`), or
//! each at its own response level in a time-domain run (`--linearise-at
//! RUN.json`, see [`super::linearise_at`]). Statistical linearisation for a
//! Gaussian response: a damper `F = c*|v|^beta*sign(v)` gets
//! `c_eq = E[F*v]/E[v^2] = beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi)`
//! (`c*sigma*sqrt(8/pi)` for beta = 2), a unilateral contact its contact
//! stiffness times `P(delta > 0) = Phi(mean/std)`.

use super::linearisation_args::LinearisationArgs;
use ridelab_model::modal::{modal_analysis_with, ModalAnalysis, Mode};
use ridelab_model::{Assembly, VehicleFile};
use ridelab_study::linear_report::ModesReport;
use std::collections::HashMap;

/// Arguments of `ridelab modes`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: LinearisationArgs,
    /// Print the modes as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Readable DOF labels: `cab pitch`, `seat heave`, ... by DOF name.
pub fn dof_labels(v: &VehicleFile) -> HashMap<String, String> {
    let mut m = HashMap::new();
    for b in &v.bodies {
        for (n, axis) in [(&b.dofs.z, "heave"), (&b.dofs.pitch, "pitch"), (&b.dofs.roll, "roll")] {
            if let Some(n) = n {
                m.insert(n.clone(), format!("{} {axis}", b.name));
            }
        }
    }
    m
}

/// Runs `ridelab modes`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (vehicle, asm) = args.model.assemble()?;
    let (lin, lin_text) = args.model.choose(&asm)?;
    let m = modal_analysis_with(&asm, &lin)?;
    let labels = dof_labels(&vehicle);
    if args.json {
        let report = ModesReport::new(&asm, &m, &lin, &lin_text);
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_human(&asm, &m, &labels, &lin_text);
    }
    Ok(())
}

fn pct(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

/// Dominant DOFs (|phi| >= 0.3), kinetic shares >= 5 % and strain shares >= 10 %, in words.
fn describe(md: &Mode, labels: &HashMap<String, String>) -> (String, String, String) {
    let label = |d: &str| labels.get(d).cloned().unwrap_or_else(|| d.to_string());
    let mut sh: Vec<_> = md.shape.iter().filter(|e| e.re.hypot(e.im) >= 0.3).collect();
    sh.sort_by(|a, b| b.re.hypot(b.im).total_cmp(&a.re.hypot(a.im)));
    let dominant =
        sh.iter().map(|e| format!("{} {:+.2}", label(&e.dof), e.re)).collect::<Vec<_>>().join(", ");
    let mut ke: Vec<_> = md.shape.iter().filter(|e| e.kinetic_share >= 0.05).collect();
    ke.sort_by(|a, b| b.kinetic_share.total_cmp(&a.kinetic_share));
    let kinetic = ke
        .iter()
        .map(|e| format!("{} {}", label(&e.dof), pct(e.kinetic_share)))
        .collect::<Vec<_>>()
        .join(", ");
    let mut se: Vec<_> = md.strain_energy.iter().filter(|s| s.share >= 0.1).collect();
    se.sort_by(|a, b| b.share.total_cmp(&a.share));
    let strain = se.iter().map(|s| format!("{} {}", s.name, pct(s.share))).collect::<Vec<_>>().join(", ");
    (dominant, kinetic, strain)
}

fn print_human(asm: &Assembly, m: &ModalAnalysis, labels: &HashMap<String, String>, lin_text: &str) {
    println!(
        "{} ({}): modes about static equilibrium (flat ground, eccentric off; {} linearisation)",
        asm.name,
        asm.mount.as_deref().unwrap_or("default mounts"),
        lin_text
    );
    println!("{:>3} {:>9} {:>7}  dominant DOFs | kinetic energy | strain energy", "#", "f (Hz)", "zeta");
    for (i, md) in m.modes.iter().enumerate() {
        let (d, k, s) = describe(md, labels);
        println!("{:>3} {:>9.3} {:>7.4}  {d}", i + 1, md.frequency_hz, md.damping_ratio);
        println!("{:>22}kinetic: {k}", "");
        println!("{:>22}strain:  {s}", "");
    }
    if !m.first_order.is_empty() {
        println!("first-order (real) modes:");
        println!("{:>3} {:>14} {:>14}  dominant state", "#", "lambda (1/s)", "tau (s)");
        for (i, f) in m.first_order.iter().enumerate() {
            let tau = f.time_constant_s.map_or("inf".to_string(), |t| format!("{t:.4e}"));
            println!("{:>3} {:>14.4e} {:>14}  {}", i + 1, f.lambda_per_s, tau, f.dominant_state);
        }
    }
}
