//! `ridelab`: thin command-line glue over the `ridelab_cli` library (the
//! parser and the subcommands live there).

use clap::Parser;

fn main() -> std::process::ExitCode {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; resets
    // SIGPIPE to its default action (Rust ignores it, which turns a closed
    // pipe into a panic in println!).
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    ridelab_model::single_threaded_linear_algebra();
    match ridelab_cli::run(ridelab_cli::Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", ridelab_cli::cmd::message(&e));
            std::process::ExitCode::from(ridelab_cli::cmd::exit_code(&e))
        }
    }
}
