//! Options shared by `modes` and `frf`: the vehicle, its mount and how its
//! amplitude-dependent elements are linearised about static equilibrium.

use super::vehicle_args::VehicleArgs;
use ridelab_model::elements::Linearisations;
use ridelab_model::{Assembly, VehicleFile};
use std::path::PathBuf;

/// Vehicle, mount kind and linearisation (`--velocity-rms` or `--linearise-at`).
#[derive(clap::Args, Clone, Debug)]
pub struct LinearisationArgs {
    /// Vehicle selection.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Mount kind (a variant of the vehicle's element sets; jiao2020: tri, pi, hi, ahi, hpi).
    #[arg(long, value_name = "KIND")]
    pub mount: Option<String>,
    /// Statistical linearisation of the quadratic and |v|^beta dampers for a
    /// Gaussian velocity of this r.m.s. across each damper, m/s (default:
    /// the tangent at rest, where they give no damping).
    #[arg(long, value_name = "M_PER_S", allow_negative_numbers = true)]
    pub velocity_rms: Option<f64>,
    /// Statistical linearisation of each amplitude-dependent element at its own
    /// response level in a time-domain run: RUN.json is the summary written by
    /// `ridelab simulate --json` (or `--out DIR`: DIR/summary.json or DIR) for the
    /// same vehicle and mount. Gaussian response: a damper F = c*|v|^beta*sign(v)
    /// gets c_eq = E[F*v]/E[v^2] = beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi)
    /// (c*sigma*sqrt(8/pi) for beta = 2) with sigma its relative-velocity r.m.s.; a
    /// unilateral contact (Bekker tyre, unilateral soil) gets its contact stiffness
    /// times P(delta > 0) = Phi(mean/std) of its compression delta.
    #[arg(long, value_name = "RUN.json")]
    pub linearise_at: Option<PathBuf>,
}

impl LinearisationArgs {
    /// Loads the vehicle and assembles the chosen mount (input errors, exit
    /// code 2); its parameters outside their plausible ranges warn on stderr
    /// ([`Assembly::implausible`]), as a run's do.
    pub fn assemble(&self) -> anyhow::Result<(VehicleFile, Assembly)> {
        let (vehicle, label) = self.vehicle.load()?;
        let asm = Assembly::new(&vehicle, self.mount.as_deref(), &label)?;
        for w in asm.implausible() {
            eprintln!("warning: {w}");
        }
        Ok((vehicle, asm))
    }

    /// The linearisation of `asm` the options choose, with its description
    /// (see [`super::linearise_at::choose`]).
    pub fn choose(&self, asm: &Assembly) -> anyhow::Result<(Linearisations, String)> {
        super::linearise_at::choose(self.velocity_rms, self.linearise_at.as_deref(), asm)
    }
}
