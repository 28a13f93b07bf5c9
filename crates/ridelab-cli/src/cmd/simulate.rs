//! `ridelab simulate`.

/// Arguments of `ridelab simulate`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `ridelab simulate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("not implemented yet")
}
