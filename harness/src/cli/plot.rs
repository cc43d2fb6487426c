//! `cssm plot`: the diagnostic plots of docs/accuracy.md.

use std::path::PathBuf;

use anyhow::{Context as _, Result};

use super::options::{self, SceneArgs};
use crate::studies::diagnostics;

/// Draw the diagnostic plots of docs/accuracy.md (tiny-skia PNGs): noise against filter
/// size, the 13-tap pattern with its jitter, the noise spectrum, per-method error heat maps
/// and histograms, and noise and error against the shadow-map resolution.
#[derive(clap::Args)]
pub struct Args {
    /// A scene with translucent casters (e.g. scenes/bottles/bottles.toml).
    pub scene: PathBuf,
    /// Methods for the error heat maps and the resolution sweep.
    #[arg(long, value_delimiter = ',', default_value = "cssm2,cssm1,wil78,end10", value_parser = options::method_parser(false))]
    pub algos: Vec<String>,
    #[command(flatten)]
    pub options: SceneArgs,
    /// Seeds per noise estimate (noise is a spread over seeds: at least 2).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(2..))]
    pub seeds: u32,
    /// Output folder.
    #[arg(long, default_value = "out/plots")]
    pub out: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, _, ctx) = options::open(&args.scene, &args.options)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    for path in diagnostics::plot_all(&ctx, &scene, &args.out, &args.algos, args.seeds)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}
