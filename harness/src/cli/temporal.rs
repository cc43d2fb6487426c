//! `cssm temporal`: flicker, error and lag under a moving light.

use std::path::PathBuf;

use anyhow::Result;

use super::options::{self, AlgosArgs, SceneArgs};
use crate::studies::temporal::{self, History};

/// Render frames while the light turns about the world's up axis (a light near vertical about
/// x), a new seed each frame, and
/// report per method, against the reference of each frame: flicker (temporal noise, net of the
/// reference's own change), RMSE, lag (error where the reference changed) and frame time.
/// Histories: `none` (each frame alone) and `reproject` (the kit's temporal accumulation,
/// wgsl/temporal_visibility.wgsl), over the same frames.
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
    /// Degrees the camera turns over the frames, about the vertical through its target (0: a
    /// still camera; the history then reprojects by each pixel's world position).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub camera_orbit_deg: f32,
    /// Comma-separated histories.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [History::None, History::Reproject])]
    pub history: Vec<History>,
    /// `reproject`: the current frame's weight in the exponential blend, in (0, 1].
    #[arg(long, default_value_t = 0.1)]
    pub blend: f32,
    /// Print one JSON record per method and history instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, method_options, ctx) = options::open(&args.scene, &args.options)?;
    // One step per frame of the reference, then per frame of each method.
    let steps = args.frames as u64 * (1 + args.algos.algos.len() as u64);
    let progress = indicatif::ProgressBar::new(steps).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {elapsed} [{msg}]")
            .expect("a valid progress template"),
    );
    let records = temporal::measure(
        &ctx,
        &scene,
        &args.algos.algos,
        &method_options,
        &temporal::Motion {
            frames: args.frames,
            orbit_deg: args.orbit_deg,
            camera_orbit_deg: args.camera_orbit_deg,
            histories: &args.history,
            blend: args.blend,
        },
        &|what| {
            progress.set_message(what.to_string());
            progress.inc(1);
        },
    )?;
    progress.finish_and_clear();
    if args.json {
        return options::print_json(&records);
    }
    println!(
        "scene {}, {}x{} image, {}x{} map, light orbit {} degrees and camera orbit {} degrees over {} frames, adapter {}\n",
        scene.source.display(),
        scene.image_size.0,
        scene.image_size.1,
        scene.shadow_map_size,
        scene.shadow_map_size,
        args.orbit_deg,
        args.camera_orbit_deg,
        args.frames,
        ctx.adapter_summary()
    );
    print!("{}", temporal::table(&records));
    Ok(())
}
