//! `cssm temporal`: flicker, error and lag under a moving light.

use std::path::PathBuf;

use anyhow::Result;

use super::options::{self, AlgosArgs, SceneArgs};
use crate::methods::options::XiMode;
use crate::methods::MethodOptions;
use crate::studies::{temporal, temporal::History, temporal_plots};

/// Render frames while the light turns about the world's up axis (a light near vertical about
/// x), a new seed each frame, and
/// report per method, against the reference of each frame: flicker (temporal noise, net of the
/// reference's own change), RMSE, lag (error where the reference changed) and frame time.
/// Histories: `none` (each frame alone) and `reproject` (the kit's temporal accumulation,
/// wgsl/temporal_visibility.wgsl), over the same frames.
#[derive(clap::Args)]
pub struct Args {
    /// A scene file (.toml) or a bare .obj, .gltf or .glb.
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
    /// `reproject`: clamp the history to this many standard deviations of CSSM2's 13-tap noise
    /// around the current frame (0: only the 3x3 neighbourhood's range, kit 0.2.0's filter).
    #[arg(long, value_name = "SIGMAS", default_value_t = 2.0)]
    pub noise_clamp: f32,
    /// `reproject`: under a turning light, shorten the history so that it lags each moving
    /// shadow by at most this many filter radii (wgsl/shadow_motion.wgsl's slide, measured over
    /// a Williams depth map of every caster; 0: off, kit 0.2's filter).
    #[arg(long, value_name = "RADII", default_value_t = 0.5)]
    pub max_lag: f32,
    /// Run the methods once per xi sequence named here (CSSM2's `--xi` values, comma-separated),
    /// to compare the noise over time; without it, once with `--xi`.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub compare_xi: Vec<XiMode>,
    /// Write two plots with this path prefix: PREFIX_error_per_frame.png (each run's RMSE frame
    /// by frame) and PREFIX_flicker.png (flicker against RMSE per method, history and xi).
    #[arg(long, value_name = "PREFIX")]
    pub plot: Option<PathBuf>,
    /// Print one JSON record per method and history instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, method_options, ctx) = options::open(&args.scene, &args.options)?;
    let xis = if args.compare_xi.is_empty() {
        vec![method_options.xi]
    } else {
        args.compare_xi.clone()
    };
    // One step per frame of the reference, then per frame of each method, per xi sequence.
    let steps = xis.len() as u64 * args.frames as u64 * (1 + args.algos.algos.len() as u64);
    let progress = indicatif::ProgressBar::new(steps).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {elapsed} [{msg}]")
            .expect("a valid progress template"),
    );
    let mut records = Vec::new();
    for xi in xis {
        let options = MethodOptions {
            xi,
            ..method_options.clone()
        };
        records.extend(temporal::measure(
            &ctx,
            &scene,
            &args.algos.algos,
            &options,
            &temporal::Motion {
                frames: args.frames,
                orbit_deg: args.orbit_deg,
                camera_orbit_deg: args.camera_orbit_deg,
                histories: &args.history,
                blend: args.blend,
                noise_clamp: args.noise_clamp,
                max_lag: args.max_lag,
            },
            &|what| {
                progress.set_message(format!("xi {xi:?}: {what}"));
                progress.inc(1);
            },
        )?);
    }
    progress.finish_and_clear();
    if let Some(prefix) = &args.plot {
        let note = format!(
            "{}, light orbit {} deg, camera orbit {} deg, {} frames, {}",
            scene.source.display(),
            args.orbit_deg,
            args.camera_orbit_deg,
            args.frames,
            ctx.adapter_summary()
        );
        for (suffix, chart) in [
            (
                "error_per_frame",
                temporal_plots::error_per_frame(&records, &note),
            ),
            (
                "flicker",
                temporal_plots::flicker_against_error(&records, &note),
            ),
        ] {
            let path = PathBuf::from(format!("{}_{suffix}.png", prefix.display()));
            chart.write(&path)?;
            eprintln!("wrote {}", path.display());
        }
    }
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
