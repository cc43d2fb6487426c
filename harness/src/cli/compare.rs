//! `cssm compare`: several methods side by side in one labelled PNG, and a table of their mean
//! visibility at the scene's `[[marks]]`.

use std::path::PathBuf;

use anyhow::{Context as _, Result};

use super::options::{self, MethodsOnScene};
use crate::plot::image_io;
use crate::studies::compare;

/// Render several methods side by side into one labelled PNG and tabulate their mean
/// visibility at the scene's `[[marks]]` (a scene file's table of named points).
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub run: MethodsOnScene,
    /// Seeds averaged for the table.
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..))]
    pub seeds: u32,
    /// Output folder (compare.png, compare.md).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, method_options, ctx) = options::open(&args.run.scene, &args.run.options)?;
    let comparison = compare::compare(
        &ctx,
        &scene,
        &args.run.algos.algos,
        &method_options,
        args.seeds,
    )?;
    let png = args.out.join("compare.png");
    image_io::write_png(&png, comparison.width, comparison.height, &comparison.image)?;
    let md = args.out.join("compare.md");
    let text = format!(
        "# cssm compare\n\n- scene: `{}`\n- adapter: {}\n- shadow map {}x{}, image {}x{} per panel\n\n{}",
        scene.source.display(),
        ctx.adapter_summary(),
        scene.shadow_map_size,
        scene.shadow_map_size,
        scene.image_size.0,
        scene.image_size.1,
        comparison.table
    );
    std::fs::write(&md, &text).with_context(|| format!("cannot write {}", md.display()))?;
    print!("{}", comparison.table);
    println!("wrote {}", png.display());
    println!("wrote {}", md.display());
    Ok(())
}
