//! One module per subcommand: its clap arguments and its `run`.

pub mod evaluate;
pub mod output;
pub mod preset;
pub mod simulate;
pub mod vehicle_args;
