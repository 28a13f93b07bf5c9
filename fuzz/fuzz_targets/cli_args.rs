//! The CLI option parsing of `simulate`, `compare`, `evaluate` and `terrain`: an
//! argument vector (the input split at newlines) into the clap parser, then
//! each command's own option checks (`prepare`), which load the vehicle,
//! assemble it and validate the run and terrain options but start no run,
//! generate no terrain and read no CSV. The first byte picks the command.
#![no_main]

use clap::Parser;
use libfuzzer_sys::fuzz_target;
use ridelab_cli::{cmd, Cli, Command};

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let sub = ["simulate", "evaluate", "terrain", "compare"][sel as usize % 4];
    let mut argv = vec!["ridelab", sub];
    argv.extend(text.split('\n').filter(|a| !a.is_empty()));
    let cli = match Cli::try_parse_from(&argv) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.render().to_string();
            return;
        }
    };
    let result = match &cli.command {
        Command::Simulate(a) => cmd::simulate::prepare(a).map(|_| ()),
        Command::Compare(a) => cmd::compare::prepare(a).map(|_| ()),
        Command::Evaluate(a) => cmd::evaluate::prepare(a).map(|_| ()),
        Command::Exposure(a) => cmd::exposure::prepare(a),
        Command::Terrain(a) => cmd::terrain::prepare(a).map(|_| ()),
        _ => Ok(()),
    };
    if let Err(e) = result {
        let _ = format!("{e:#}");
        let _ = cmd::exit_code(&e);
    }
});
