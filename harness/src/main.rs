//! `cssm`: validate the WGSL kit, render scenes with it headless, and measure its shadows. The
//! subcommands live in `cssm::cli`, one file each.

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    match cssm::cli::run(cssm::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cssm: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
