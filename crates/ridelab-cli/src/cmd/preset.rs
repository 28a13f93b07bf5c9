//! `ridelab preset list|export NAME`.

use ridelab_model::presets;

/// Arguments of `ridelab preset`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// List the built-in vehicles.
    List {
        /// Print the list as JSON (name, description, mount kinds, seat variants).
        #[arg(long)]
        json: bool,
    },
    /// Print a built-in vehicle as a TOML file that `--vehicle FILE` reads back.
    Export {
        /// Preset name.
        name: String,
    },
}

/// Runs `ridelab preset`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::List { json } => {
            let mut list = Vec::new();
            for n in presets::NAMES {
                let v = presets::by_name(n)?;
                if json {
                    list.push(serde_json::json!({
                        "name": n,
                        "description": v.vehicle.description,
                        "mounts": v.mount_kinds(),
                        "seats": v.seat_kinds(),
                    }));
                } else {
                    println!("{n}\t{}\tmounts: {}", v.vehicle.description, v.mount_kinds().join(", "));
                }
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&list)?);
            }
        }
        Action::Export { name } => {
            if !presets::NAMES.contains(&name.as_str()) {
                crate::usage!(
                    "preset export: unknown preset `{name}`; built-in presets: {}",
                    presets::NAMES.join(", ")
                );
            }
            let v = presets::by_name(&name)?;
            println!(
                "# ridelab vehicle file: preset `{name}`, exported by ridelab {}.",
                env!("CARGO_PKG_VERSION")
            );
            println!("# Units are in the key names (m, kg, s, N, rad). `source` fields give provenance:");
            println!("# [T1]-[T3] the paper's tables, [Eq n] its equations, [A] assumptions of the model");
            println!(
                "# document docs/model-jiao2020.md, model §n its sections. Edit and load with --vehicle FILE."
            );
            println!();
            print!("{}", v.to_toml_string());
        }
    }
    Ok(())
}
