//! `cssm bench`: run time against error, per scene, shadow-map resolution and method.

use std::path::PathBuf;

use anyhow::{bail, Result};

use super::options::{self, SceneArgs};
use crate::studies::bench::{self, BenchOptions};

/// Benchmark run time against error: per scene, shadow-map resolution and method, the
/// median over rounds of the generation and apply (lighting) times from GPU timestamp
/// queries, the wall clock, and the RMSE against the exact reference, beside CSSM2's RMSE
/// at equal run time (CSSM2 averaged over the frames the method's time buys; with cssm2 in
/// --algos). The methods' frames interleave (one frame of each per round, the order rotated
/// every round) and ratios are medians of per-round ratios with their interquartile range;
/// the first method is measured twice (its A/A line reads 1.00 within the noise). Never a test.
#[derive(clap::Args)]
pub struct Args {
    /// Scene files (.toml) or bare .obj, .gltf or .glb files.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    /// Comma-separated methods.
    #[arg(long, value_delimiter = ',', default_value = "wil78,cssm2,cssm1", value_parser = options::method_parser(false))]
    pub algos: Vec<String>,
    /// Comma-separated shadow-map resolutions (default: each scene's own).
    #[arg(long, value_delimiter = ',')]
    pub resolutions: Vec<u32>,
    #[command(flatten)]
    pub options: SceneArgs,
    /// Timed rounds (one frame of every method each, after the warm-up).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    pub reps: u32,
    /// Untimed rounds before them.
    #[arg(long, default_value_t = 1)]
    pub warmup: u32,
    /// Seeds for each row's RMSE against the reference (0: skip it).
    #[arg(long, default_value_t = 4)]
    pub rmse_seeds: u32,
    /// Print one JSON record per row instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also draw the run-time-against-error chart (PNG) here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Refuse to run on a CPU adapter (lavapipe, llvmpipe, SwiftShader, WARP): for scripts whose
    /// numbers are meant to come from a GPU (scripts/gpu_bench.sh).
    #[arg(long)]
    pub require_gpu: bool,
}

pub fn run(args: Args) -> Result<()> {
    let bench_options = BenchOptions {
        reps: args.reps,
        warmup: args.warmup,
        rmse_seeds: args.rmse_seeds,
    };
    let ctx = options::gpu()?;
    if args.require_gpu && ctx.info.device_type == wgpu::DeviceType::Cpu {
        bail!(
            "--require-gpu: the adapter is a CPU rasteriser ({}); run on a machine with a GPU and its Vulkan driver, or leave --require-gpu out",
            ctx.adapter_summary()
        );
    }
    let max = ctx.device.limits().max_texture_dimension_2d;
    if let Some(r) = args.resolutions.iter().find(|&&r| r == 0 || r > max) {
        bail!("--resolutions: {r} is outside 1..={max}");
    }
    let mut scenes = Vec::new();
    for path in &args.scenes {
        scenes.push(options::load(path, &args.options)?);
    }
    let rows: u64 = scenes.len() as u64
        * (args.resolutions.len().max(1) * (args.algos.len() + 1)) as u64
        * (args.reps + args.warmup) as u64;
    let progress = indicatif::ProgressBar::new(rows).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {elapsed} [{msg}]")
            .expect("progress template"),
    );
    let mut records = Vec::new();
    for (scene, method_options) in &scenes {
        let own = [scene.shadow_map_size];
        let resolutions = if args.resolutions.is_empty() {
            &own[..]
        } else {
            &args.resolutions
        };
        records.extend(bench::bench_scene(
            &ctx,
            scene,
            &args.algos,
            resolutions,
            method_options,
            &bench_options,
            &progress,
        )?);
    }
    progress.finish_and_clear();
    let (w, h) = scenes[0].0.image_size;
    if args.json {
        options::print_json(&records)?;
    } else {
        println!(
            "adapter {}; image {w}x{h}; median of {} interleaved rounds (order rotated per round) after {} warm-up; GPU timestamps\n",
            ctx.adapter_summary(),
            args.reps,
            args.warmup
        );
        print!("{}", bench::table(&records));
    }
    if let Some(path) = &args.plot {
        let note = format!("cssm bench, {w}x{h}, {}", ctx.info.name);
        bench::plot(&records, &note).write(path)?;
        eprintln!("cssm: wrote {}", path.display());
    }
    Ok(())
}
