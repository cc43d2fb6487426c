//! The `cssm` command: one file per subcommand, each with its clap `Args`, its `run` and its
//! report. `options` holds the flags several subcommands share.

pub mod accuracy;
pub mod bench;
pub mod compare;
pub mod generate;
pub mod materials;
pub mod measure;
pub mod options;
pub mod plot;
pub mod probe;
pub mod render;
pub mod stress;
pub mod temporal;
pub mod validate;
pub mod wesl;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "cssm",
    version,
    about = "Colored Stochastic Shadow Maps (McGuire & Enderton 2011): WGSL kit harness",
    long_about = "Validates the WGSL kit (naga and Tint), renders OBJ and glTF scenes headless with it on \
                  lavapipe or any Vulkan adapter (wgpu's GL backend as the fallback), and measures \
                  its shadows against an exact CPU ray cast.\n\n\
                  With no subcommand, renders scenes/bottles/bottles.toml (the paper's Figure 1) into out/."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands: one row each, the file beside this one that runs it.
#[derive(Subcommand)]
pub enum Command {
    Render(render::Args),
    Probe(probe::Args),
    Compare(compare::Args),
    Accuracy(accuracy::Args),
    Bench(bench::Args),
    Materials(materials::Args),
    Measure(measure::Args),
    Plot(plot::Args),
    Stress(stress::Args),
    Temporal(temporal::Args),
    Validate(validate::Args),
    Wesl(wesl::Args),
    Generate(generate::Args),
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => render::run_default(),
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Probe(a)) => probe::run(a),
        Some(Command::Compare(a)) => compare::run(a),
        Some(Command::Accuracy(a)) => accuracy::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Materials(a)) => materials::run(a),
        Some(Command::Measure(a)) => measure::run(a),
        Some(Command::Plot(a)) => plot::run(a),
        Some(Command::Stress(a)) => stress::run(a),
        Some(Command::Temporal(a)) => temporal::run(a),
        Some(Command::Validate(a)) => validate::run(a),
        Some(Command::Wesl(a)) => wesl::run(a),
        Some(Command::Generate(a)) => generate::run(a),
    }
}
