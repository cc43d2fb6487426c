//! `cssm measure`: the studies behind the kit's defaults, each printed as its table.

use std::path::PathBuf;

use anyhow::{bail, Result};

use super::options::{self, SceneArgs};
use crate::studies::{cssm2_variants, incidence, particles_fog};

/// The studies behind the design choices: `particles` (per-fragment against per-vertex
/// lookup, planar against depth-spread billboards) and `fog` (planes against the ray march,
/// clipping to the light's volume), docs/particles_fog.md; `jitter` (eq. 4's readings on
/// magnified and minified views), `variants` (bilinear taps, a shared xi, equal-time
/// averaging), `temporal` (exponential averaging over frames) and `incidence` (the error of
/// the deep map and CSSM2 on translucent receivers by the light's incidence), docs/accuracy.md.
#[derive(clap::Args)]
pub struct Args {
    #[arg(value_enum)]
    pub study: Study,
    /// A scene with particles (or fog).
    pub scene: PathBuf,
    #[command(flatten)]
    pub options: SceneArgs,
    /// Frames (seeds) per case (`temporal`: frames in all); noise is a spread over frames: at
    /// least 2.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(2..))]
    pub reps: u32,
    /// Print one JSON record per row instead of the table.
    #[arg(long)]
    pub json: bool,
    /// `temporal`: also draw the convergence chart (PNG) here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// The studies of `cssm measure`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Study {
    /// Per-fragment against per-vertex particle lookups; depth spread (docs/particles_fog.md).
    Particles,
    /// Fog planes against the ray march; clipping to the light (docs/particles_fog.md).
    Fog,
    /// Eq. 4's readings on magnified and minified views (docs/accuracy.md).
    Jitter,
    /// CSSM2's measured variants: bilinear taps, xi, equal time (docs/accuracy.md).
    Variants,
    /// Exponential averaging over frames (docs/accuracy.md).
    Temporal,
    /// The deep map's and CSSM2's error on translucent receivers by |N.L| (docs/accuracy.md).
    Incidence,
}

pub fn run(args: Args) -> Result<()> {
    if args.plot.is_some() && args.study != Study::Temporal {
        bail!("--plot is for `measure temporal`");
    }
    let (scene, method_options, ctx) = options::open(&args.scene, &args.options)?;
    let reps = args.reps;
    let (w, h) = scene.image_size;
    let head = format!(
        "{}, {w}x{h} image, {}^2 map, cssm2, {reps} frames per case, adapter {}\n",
        scene.source.display(),
        scene.shadow_map_size,
        ctx.adapter_summary()
    );
    match args.study {
        Study::Particles => {
            let rows = particles_fog::particles(&ctx, &scene, reps)?;
            if args.json {
                return options::print_json(&rows);
            }
            println!("{head}\n| lookup | depth spread | apply ms | noise in particle pixels | banding through the smoke |\n|---|---|---|---|---|");
            for r in &rows {
                println!(
                    "| {} | {} | {:.1} | {:.4} | {:.4} |",
                    r.lighting, r.depth_spread, r.apply_ms, r.particle_noise, r.banding
                );
            }
        }
        Study::Fog => {
            let rows = particles_fog::fog(&ctx, &scene, reps)?;
            if args.json {
                return options::print_json(&rows);
            }
            println!("{head}\n| fog | planes / steps | clipped to the light | apply ms | RMSE per frame | error of the mean (banding) | noise |\n|---|---|---|---|---|---|---|");
            for r in &rows {
                println!(
                    "| {} | {} | {} | {:.1} | {:.4} | {:.4} | {:.4} |",
                    r.method, r.count, r.clip_to_light, r.apply_ms, r.rmse, r.mean_error, r.noise
                );
            }
        }
        Study::Jitter | Study::Variants => {
            let jitter = args.study == Study::Jitter;
            let rows = if jitter {
                cssm2_variants::jitter(&ctx, &scene, reps)?
            } else {
                cssm2_variants::variants(&ctx, &scene, reps)?
            };
            if args.json {
                return options::print_json(&rows);
            }
            // Blockiness is the jitter study's measure.
            println!(
                "{head}\n| view | variant | RMSE | bias | noise | chroma RMSE |{} ms |\n|---|---|---|---|---|---|{}---|",
                if jitter { " blockiness |" } else { "" },
                if jitter { "---|" } else { "" }
            );
            for r in &rows {
                let blockiness = if jitter {
                    format!(" {:.3} |", r.blockiness)
                } else {
                    String::new()
                };
                println!(
                    "| {} | {} | {:.4} | {:+.4} | {:.4} | {:.4} |{blockiness} {:.1} |",
                    r.view, r.variant, r.rmse, r.bias, r.noise, r.chroma_rmse, r.ms
                );
            }
        }
        Study::Incidence => {
            let options = crate::methods::MethodOptions {
                shadow_map_size: scene.shadow_map_size,
                ..method_options
            };
            let rows = incidence::incidence(&ctx, &scene, &options, &["deep", "cssm2"], reps)?;
            if args.json {
                return options::print_json(&rows);
            }
            println!("{}, {w}x{h} image, {}^2 map, {reps} seeds, adapter {}\n\nTranslucent receivers (the camera's nearest lit glass) against the exact reference, by the light's incidence |N.L|:\n\n| method | abs(N.L) | points | RMSE | share of the squared error |\n|---|---|---|---|---|",
                scene.source.display(), scene.shadow_map_size, ctx.adapter_summary());
            for r in &rows {
                println!(
                    "| {} | {:.1}-{:.1} | {} | {:.4} | {:.3} |",
                    r.algo, r.incidence_from, r.incidence_to, r.points, r.rmse, r.share
                );
            }
        }
        Study::Temporal => {
            let rows = cssm2_variants::temporal(&ctx, &scene, reps)?;
            if args.json {
                options::print_json(&rows)?;
            } else {
                println!("{head}\n| xi | frame | RMSE of the frame | running mean | exponential 0.25 | exponential 0.1 |\n|---|---|---|---|---|---|");
                for r in rows
                    .iter()
                    .filter(|r| r.frame.is_power_of_two() || r.frame == reps)
                {
                    println!(
                        "| {} | {} | {:.4} | {:.4} | {:.4} | {:.4} |",
                        r.xi, r.frame, r.rmse_single, r.rmse_mean, r.rmse_ema_0_25, r.rmse_ema_0_1
                    );
                }
            }
            if let Some(path) = &args.plot {
                let note = format!(
                    "cssm measure temporal {}, {}",
                    scene.source.display(),
                    ctx.info.name
                );
                cssm2_variants::temporal_chart(&rows, &note).write(path)?;
                eprintln!("cssm: wrote {}", path.display());
            }
        }
    }
    Ok(())
}
