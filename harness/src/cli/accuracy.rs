//! `cssm accuracy`: each method's error against the exact reference at the camera's lit
//! shading points.

use anyhow::Result;

use super::options::{self, MethodsOnScene};
use crate::gpu::scene::GpuScene;
use crate::methods;
use crate::reference::Reference;
use crate::studies::accuracy;

/// Each method's error against the exact reference (a CPU ray cast) at the camera's lit
/// shading points: RMSE and bias per channel, noise over seeds, chroma error, FLIP, time.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub run: MethodsOnScene,
    /// Seeds per method (noise needs at least 2).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..))]
    pub seeds: u32,
    /// Print one JSON record per method instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (scene, method_options, ctx) = options::open(&args.run.scene, &args.run.options)?;
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    let start = std::time::Instant::now();
    let points = accuracy::Populations::find(&ctx, &scene, &gpu_scene, &Reference::new(&scene))?;
    let (opaque, translucent) = points.counts();
    eprintln!(
        "cssm: reference at {opaque} opaque and {translucent} translucent shading points in {:.0} ms",
        start.elapsed().as_secs_f64() * 1e3
    );
    let mut records = Vec::new();
    for algo in &args.run.algos.algos {
        let method = methods::create_for(algo, &ctx, &scene, &gpu_scene, &method_options)?;
        if let Some(c) = method.choice() {
            eprintln!("cssm: auto chose {}: {}", c.chosen, c.reason);
        }
        eprintln!("cssm: accuracy of {algo} over {} seed(s)", args.seeds);
        records.push(accuracy::evaluate(
            &ctx,
            &scene,
            &gpu_scene,
            method.as_ref(),
            &points,
            args.seeds,
        )?);
    }
    if args.json {
        return options::print_json(&records);
    }
    println!(
        "scene {}, {}x{} image, {}x{} map, adapter {}\n",
        scene.source.display(),
        scene.image_size.0,
        scene.image_size.1,
        scene.shadow_map_size,
        scene.shadow_map_size,
        ctx.adapter_summary()
    );
    print!("{}", accuracy::table(&records, args.seeds));
    Ok(())
}
