//! `cssm probe`: the visibility at world-space points, as CSV.

use std::path::PathBuf;

use anyhow::Result;

use super::options::{self, MethodArgs, REFERENCE};
use crate::gpu::scene::GpuScene;
use crate::methods;
use crate::receivers::probe::{self, ProbeOptions, ProbeResult};
use crate::reference::Reference;

/// Print the visibility I/L at world-space points as CSV: x,y,z,r,g,b,sr,sg,sb
/// (mean over seeds, then the standard deviation over seeds).
#[derive(clap::Args)]
pub struct Args {
    /// A scene file (.toml) or a bare .obj, .gltf or .glb.
    pub scene: PathBuf,
    /// CSV file of `x,y,z` lines (world-space points on surfaces), or `x,y,z,nx,ny,nz` with
    /// the surface normal (for the receiver-plane depth bias; without it, the normal of the
    /// surface under the point, found by the reference ray cast).
    #[arg(long)]
    pub points: PathBuf,
    #[command(flatten)]
    pub method: MethodArgs,
    /// Number of seeds to average (the scene's seed, seed + 1, ...).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub seeds: u32,
    /// Screen footprint handed to the lookup's jitter (eq. 4), in shadow-map texels per pixel.
    #[arg(long, default_value_t = 1.0)]
    pub footprint: f32,
}

pub fn run(args: Args) -> Result<()> {
    let mut points = probe::read_points(&args.points)?;
    if args.method.algo == REFERENCE {
        let (scene, _) = options::load(&args.scene, &args.method.scene)?;
        let at: Vec<glam::Vec3> = points.iter().map(|p| p.position).collect();
        let mean = Reference::new(&scene).visibility_many(&at);
        let result = ProbeResult {
            std_dev: vec![glam::Vec3::ZERO; at.len()],
            points: at,
            mean,
            seeds: 1,
        };
        print!("{}", result.to_csv());
        return Ok(());
    }
    let (scene, method_options, ctx) = options::open(&args.scene, &args.method.scene)?;
    if points.iter().any(|p| p.normal.is_none()) {
        let (filled, missing) = probe::fill_normals(&Reference::new(&scene), &mut points);
        eprintln!(
            "cssm: {filled} point(s) without a normal took the surface's under them (for the receiver-plane bias){}",
            if missing > 0 {
                format!("; {missing} lie on no surface and get the constant bias only")
            } else {
                String::new()
            }
        );
    }
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    let method = methods::create_for(&args.method.algo, &ctx, &scene, &gpu_scene, &method_options)?;
    if let Some(c) = method.choice() {
        eprintln!("cssm: auto chose {}: {}", c.chosen, c.reason);
    }
    eprintln!(
        "cssm: probing {} points over {} seed(s) with {}",
        points.len(),
        args.seeds,
        method.name()
    );
    let result = probe::probe(
        &ctx,
        &scene,
        &gpu_scene,
        method.as_ref(),
        &points,
        &ProbeOptions {
            seeds: args.seeds,
            footprint_texels: args.footprint,
        },
    )?;
    print!("{}", result.to_csv());
    Ok(())
}
