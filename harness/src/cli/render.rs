//! `cssm render`: the lit image, a picture of the shadow map and `report.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};

use super::options::{self, MethodArgs, REFERENCE};
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::kit::validate;
use crate::methods::{self, ShadowMethod};
use crate::plot::image_io;
use crate::receivers::camera::{self, RenderOutput};
use crate::receivers::shading_points;
use crate::reference::Reference;
use crate::scene::{self, Scene};

/// Render the lit image, a picture of the shadow map and a report.
#[derive(clap::Args)]
pub struct Args {
    /// A scene file (.toml) or a bare .obj, .gltf or .glb (a glTF's own light and camera where it has them; else white light straight down -Y, framed camera).
    pub scene: PathBuf,
    #[command(flatten)]
    pub method: MethodArgs,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// `cssm` with no subcommand: exactly `cssm render scenes/bottles/bottles.toml`, every flag at
/// its default.
pub fn run_default() -> Result<()> {
    let default = validate::repo_root().join("scenes/bottles/bottles.toml");
    let default = default.canonicalize().unwrap_or(default);
    eprintln!(
        "cssm: no subcommand; rendering the default scene {}",
        default.display()
    );
    #[derive(clap::Parser)]
    struct Defaults {
        #[command(flatten)]
        args: Args,
    }
    let Ok(Defaults { mut args }) =
        <Defaults as clap::Parser>::try_parse_from(["cssm", "scene.toml"])
    else {
        unreachable!("`cssm render` parses with its defaults")
    };
    args.scene = default;
    run(args)
}

pub fn run(args: Args) -> Result<()> {
    if args.method.algo == REFERENCE {
        return run_reference(&args);
    }
    let (scene, method_options, ctx) = options::open(&args.scene, &args.method.scene)?;
    let start = std::time::Instant::now();
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    ctx.wait("scene upload")?;
    let upload_ms = start.elapsed().as_secs_f64() * 1e3;
    let method = methods::create_for(&args.method.algo, &ctx, &scene, &gpu_scene, &method_options)?;
    eprintln!(
        "cssm: rendering {} triangles, {}x{} shadow map, {}x{} image with {}",
        scene.triangle_count(),
        scene.shadow_map_size,
        scene.shadow_map_size,
        scene.image_size.0,
        scene.image_size.1,
        method.name()
    );
    if let Some(c) = method.choice() {
        eprintln!("cssm: auto chose {}: {}", c.chosen, c.reason);
    }
    eprintln!("cssm: plan: {}", method.plan().summary);
    let start = std::time::Instant::now();
    let output = camera::render(&ctx, &scene, &gpu_scene, method.as_ref())?;
    let render_ms = start.elapsed().as_secs_f64() * 1e3;
    let algo = method.name();
    let lit = args.out.join(format!("lit_{algo}.png"));
    image_io::write_png(&lit, output.width, output.height, &output.image)?;
    let (sw, sh, picture) = method.shadow_map_picture(&ctx)?;
    let map = args.out.join(format!("shadow_map_{algo}.png"));
    image_io::write_png(&map, sw, sh, &picture)?;
    let report = report(
        &ctx,
        &scene,
        method.as_ref(),
        &output,
        &[
            ("GPU upload", upload_ms),
            (
                "render (pipelines, shadow passes, camera pass, readback)",
                render_ms,
            ),
        ],
        &[&lit, &map],
    );
    let report_path = write_report(&args.out, &report)?;
    println!("wrote {}", lit.display());
    println!("wrote {}", map.display());
    println!("wrote {}", report_path.display());
    for (name, ms) in &output.timings {
        println!("  {name}: {ms:.3} ms");
    }
    Ok(())
}

/// `report.md` of a GPU render.
fn report(
    ctx: &GpuContext,
    scene: &Scene,
    method: &dyn ShadowMethod,
    output: &RenderOutput,
    wall: &[(&str, f64)],
    files: &[&Path],
) -> String {
    let mut r = String::new();
    let _ = writeln!(
        r,
        "# cssm render report\n\n- scene: `{}`",
        scene.source.display()
    );
    let _ = writeln!(
        r,
        "- triangles: {} (degenerate dropped: {})",
        scene.triangle_count(),
        scene.dropped_degenerate
    );
    let _ = writeln!(r, "- adapter: {}", ctx.adapter_summary());
    let _ = writeln!(r, "- method: {}", method.describe());
    if let Some(c) = method.choice() {
        let _ = writeln!(r, "- chosen by auto: {} ({})", c.chosen, c.reason);
    }
    let _ = writeln!(r, "- plan: {}", method.plan().summary);
    let _ = writeln!(
        r,
        "- image: {}x{}, seed {}",
        output.width, output.height, scene.seed
    );
    let _ = writeln!(
        r,
        "- depth bias: constant {:.2e} (light-depth units) plus the receiver plane",
        scene.depth_bias(methods::default_depth_bias(method))
    );
    let _ = writeln!(r, "- {}", scene::materials::summary(&scene.materials));
    if !scene.warnings.is_empty() {
        r.push_str("\n## Material warnings\n\n");
        for w in &scene.warnings {
            let _ = writeln!(r, "- {w}");
        }
    }
    r.push_str("\n## Wall-clock times (CPU clock)\n\n| stage | ms |\n|---|---|\n");
    let loads = scene.load_times.iter().map(|(s, ms)| (s.as_str(), *ms));
    for (stage, ms) in loads.chain(wall.iter().copied()) {
        let _ = writeln!(r, "| {stage} | {ms:.1} |");
    }
    let _ = write!(
        r,
        "\n## Pass times ({})\n\nOne frame, not a benchmark: single run, no warm-up.\n\n| pass | ms |\n|---|---|\n",
        if output.gpu_timestamps {
            "GPU timestamp queries"
        } else {
            "CPU clock around submit + wait"
        }
    );
    for (name, ms) in &output.timings {
        let _ = writeln!(r, "| {name} | {ms:.3} |");
    }
    r.push_str(&files_section(files));
    r
}

fn files_section(files: &[&Path]) -> String {
    let mut r = String::from("\n## Files\n\n");
    for f in files {
        let _ = writeln!(r, "- `{}`", f.display());
    }
    r
}

fn write_report(out: &Path, report: &str) -> Result<PathBuf> {
    let path = out.join("report.md");
    std::fs::write(&path, report).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// `--algo reference`: the CPU ray cast at the camera's shading points.
fn run_reference(args: &Args) -> Result<()> {
    let (scene, _, ctx) = options::open(&args.scene, &args.method.scene)?;
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    let points = shading_points::ShadingPoints::find(&ctx, &scene, &gpu_scene)?;
    let start = std::time::Instant::now();
    let reference = Reference::new(&scene);
    let visibility = shading_points::reference_visibility(&reference, &points);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let rgb = points.composite(&visibility);
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let lit = args.out.join("lit_reference.png");
    image_io::write_png(&lit, points.width, points.height, &rgba)?;
    let mut report = format!(
        "# cssm render report\n\n- scene: `{}`\n- adapter: {}\n- method: reference (CPU ray cast through a BVH, {} shading points in {ms:.0} ms)\n- image: {}x{}: ambient + direct x visibility of the nearest opaque surface per pixel (no translucent surfaces, particles or fog in view)\n",
        scene.source.display(),
        ctx.adapter_summary(),
        points.measured().len(),
        points.width,
        points.height,
    );
    report.push_str(&files_section(&[&lit]));
    let report_path = write_report(&args.out, &report)?;
    println!("wrote {}", lit.display());
    println!("wrote {}", report_path.display());
    Ok(())
}
