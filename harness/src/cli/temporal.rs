//! `cssm temporal`: flicker, error and lag under a moving light.

use std::path::PathBuf;

use anyhow::Result;

use super::options::{self, AlgosArgs, SceneArgs};
use crate::studies::temporal;

/// Render frames while the light turns about the world's up axis (a light near vertical about
/// x), a new seed each frame, and
/// report per method, against the reference of each frame: flicker (temporal noise, net of the
/// reference's own change), RMSE, lag (error where the reference changed) and frame time.
/// Each frame stands alone (history `none`; a temporal filter is not built yet).
#[derive(clap::Args)]
pub struct Args {
    /// A scene file (.toml) or a bare .obj.
    pub scene: PathBuf,
    #[command(flatten)]
    pub algos: AlgosArgs,
    #[command(flatten)]
    pub options: SceneArgs,
    /// Frames rendered (at least 2).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(2..))]
    pub frames: u32,
    /// Degrees the light turns over the frames (0: a still light, only the seed changes).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub orbit_deg: f32,
    /// Print one JSON record per method instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, method_options, ctx) = options::open(&args.scene, &args.options)?;
    let records = temporal::measure(
        &ctx,
        &scene,
        &args.algos.algos,
        &method_options,
        args.frames,
        args.orbit_deg,
        &|what| eprintln!("cssm: temporal: {what}"),
    )?;
    if args.json {
        return options::print_json(&records);
    }
    println!(
        "scene {}, {}x{} image, {}x{} map, light orbit {} degrees over {} frames, adapter {}\n",
        scene.source.display(),
        scene.image_size.0,
        scene.image_size.1,
        scene.shadow_map_size,
        scene.shadow_map_size,
        args.orbit_deg,
        args.frames,
        ctx.adapter_summary()
    );
    print!("{}", temporal::table(&records));
    Ok(())
}
