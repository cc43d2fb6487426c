//! `cssm`: validate the WGSL kit, render scenes with it headless, and probe its shadows.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use clap::{Args, Parser, Subcommand};

use cssm::gpu::GpuContext;
use cssm::gpu_scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::{image_io, probe, render, scene, validate};

#[derive(Parser)]
#[command(
    name = "cssm",
    version,
    about = "Colored Stochastic Shadow Maps (McGuire & Enderton 2011): WGSL kit harness",
    long_about = "Validates the WGSL kit (naga and Tint), renders OBJ scenes headless with it on \
                  lavapipe or any Vulkan adapter (wgpu's GL backend as the fallback), and probes \
                  shadow visibility at points for accuracy work.\n\n\
                  With no subcommand, renders scenes/bottles/bottles.toml (the paper's Figure 1) into out/."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render the lit image, a picture of the shadow map and a report.
    Render {
        /// A scene file (.toml) or a bare .obj (white light straight down -Y, framed camera).
        scene: PathBuf,
        #[command(flatten)]
        method: MethodArgs,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Print the visibility I/L at world-space points as CSV: x,y,z,r,g,b,sr,sg,sb
    /// (mean over seeds, then the standard deviation over seeds).
    Probe {
        /// A scene file (.toml) or a bare .obj.
        scene: PathBuf,
        /// CSV file of `x,y,z` lines (world-space points on surfaces), or `x,y,z,nx,ny,nz` with
        /// the surface normal (for the receiver-plane depth bias; without it, the normal of the
        /// surface under the point, found by the reference ray cast).
        #[arg(long)]
        points: PathBuf,
        #[command(flatten)]
        method: MethodArgs,
        /// Number of seeds to average (the scene's seed, seed + 1, ...).
        #[arg(long, default_value_t = 1)]
        seeds: u32,
        /// Screen footprint handed to the lookup's jitter (eq. 4), in shadow-map texels per pixel.
        #[arg(long, default_value_t = 1.0)]
        footprint: f32,
    },
    /// Render several methods side by side into one labelled PNG and tabulate their mean
    /// visibility at the scene's `[[marks]]`.
    Compare {
        /// A scene file (.toml, with `[[marks]]` for the table) or a bare .obj.
        scene: PathBuf,
        /// Comma-separated methods.
        #[arg(long, value_delimiter = ',', default_values_t = every_method())]
        algos: Vec<String>,
        #[command(flatten)]
        variant: VariantArgs,
        /// Seeds averaged for the table.
        #[arg(long, default_value_t = 16)]
        seeds: u32,
        /// Output folder (compare.png, compare.md).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Each method's error against the exact reference (a CPU ray cast) at the camera's lit
    /// shading points: RMSE and bias per channel, noise over seeds, chroma error, FLIP, time.
    Accuracy {
        /// A scene file (.toml) or a bare .obj.
        scene: PathBuf,
        /// Comma-separated methods.
        #[arg(long, value_delimiter = ',', default_values_t = every_method())]
        algos: Vec<String>,
        #[command(flatten)]
        variant: VariantArgs,
        /// Seeds per method (noise needs at least 2).
        #[arg(long, default_value_t = 8)]
        seeds: u32,
        /// Print one JSON record per method instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Benchmark run time against error: per scene, shadow-map resolution and method, the
    /// median over repetitions of the generation and apply (lighting) times from GPU timestamp
    /// queries, the wall clock, and the RMSE against the exact reference, beside CSSM2's RMSE
    /// at equal run time (CSSM2 averaged over the frames the method's time buys; with cssm2 in
    /// --algos). Never a test.
    Bench {
        /// Scene files (.toml) or bare .obj files.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Comma-separated methods.
        #[arg(long, value_delimiter = ',', default_value = "wil78,cssm2,cssm1")]
        algos: Vec<String>,
        /// Comma-separated shadow-map resolutions (default: each scene's own).
        #[arg(long, value_delimiter = ',')]
        resolutions: Vec<u32>,
        #[command(flatten)]
        variant: VariantArgs,
        /// Timed repetitions per row (after the warm-up).
        #[arg(long, default_value_t = 5)]
        reps: u32,
        /// Untimed frames before them.
        #[arg(long, default_value_t = 1)]
        warmup: u32,
        /// Seeds for each row's RMSE against the reference (0: skip it).
        #[arg(long, default_value_t = 4)]
        rmse_seeds: u32,
        /// Print one JSON record per row instead of the table.
        #[arg(long)]
        json: bool,
        /// Also draw the run-time-against-error chart (PNG) here.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The studies behind the design choices: `particles` (per-fragment against per-vertex
    /// lookup, planar against depth-spread billboards) and `fog` (planes against the ray march,
    /// clipping to the light's volume), docs/particles_fog.md; `jitter` (eq. 4's readings on
    /// magnified and minified views), `variants` (bilinear taps, a shared xi, equal-time
    /// averaging) and `temporal` (exponential averaging over frames), docs/accuracy.md.
    Measure {
        /// `particles`, `fog`, `jitter`, `variants` or `temporal`.
        #[arg(value_parser = ["particles", "fog", "jitter", "variants", "temporal"])]
        study: String,
        /// A scene with particles (or fog).
        scene: PathBuf,
        #[command(flatten)]
        variant: VariantArgs,
        /// Frames (seeds) per case (`temporal`: frames in all).
        #[arg(long, default_value_t = 8)]
        reps: u32,
        /// Print one JSON record per row instead of the table.
        #[arg(long)]
        json: bool,
        /// `temporal`: also draw the convergence chart (PNG) here.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Draw the diagnostic plots of docs/accuracy.md (tiny-skia PNGs): noise against filter
    /// size, the 13-tap pattern with its jitter, the noise spectrum, per-method error heat maps
    /// and histograms, and noise and error against the shadow-map resolution.
    Plot {
        /// A scene with translucent casters (e.g. scenes/bottles/bottles.toml).
        scene: PathBuf,
        /// Methods for the error heat maps and the resolution sweep.
        #[arg(long, value_delimiter = ',', default_value = "cssm2,cssm1,wil78,end10")]
        algos: Vec<String>,
        #[command(flatten)]
        variant: VariantArgs,
        /// Seeds per noise estimate (at least 2).
        #[arg(long, default_value_t = 8)]
        seeds: u32,
        /// Output folder.
        #[arg(long, default_value = "out/plots")]
        out: PathBuf,
    },
    /// The numerical-stability sweep of docs/stability.md: acne, light leaks, the error of
    /// stacked sheets and NaN/inf over light angles, formats, sheet counts and spacings, methods,
    /// depth ranges, distance from the origin, map sizes, a spot light and extreme t and alpha;
    /// one factor at a time around a base cell. Unsafe cells are results (the envelope's edge),
    /// not failures.
    Stress {
        /// A short sweep (about a third of the cells), for a quick look.
        #[arg(long)]
        quick: bool,
        /// Print one JSON record per cell instead of the table.
        #[arg(long)]
        json: bool,
        /// Scratch folder for the generated cells.
        #[arg(long, default_value = "out/stress")]
        out: PathBuf,
    },
    /// Validate every WGSL module with naga (and Tint, when node and `npm ci` are there).
    Validate,
    /// Write the kit as a WESL package (wesl.toml, shaders/*.wesl, and weslBundle.js with a
    /// package.json for wesl-js), generated from wgsl/:
    /// each module imports what its `requires:` names; receivers import the method's
    /// visibility module under `@if(visibility_cssm2)` (and so on), a feature flag the linker
    /// sets. Use it as the package `cssm`: `import cssm::cssm2_lookup::cssm2_shadowed_light_color;`.
    Wesl {
        /// Folder to write the package into.
        #[arg(long, default_value = "out/wesl")]
        out: PathBuf,
        /// Also write these shaders (outside the kit, composed by their `requires:` and
        /// `composes-with:` headers) as WESL modules importing the package, into OUT/user/.
        #[arg(long = "user", value_name = "FILE", num_args = 1..)]
        user: Vec<PathBuf>,
    },
    /// Write one of the paper's scenes (OBJ, MTL, textures, scene file): bottles (Figure 1),
    /// scarf_gel (Figure 5), building (Figure 8), game (Figure 7 stand-in, a million triangles).
    Generate {
        /// The scene's name.
        name: String,
        /// Output folder (default: scenes/NAME for the small committed ones, out/NAME for game).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args)]
struct MethodArgs {
    /// Shadow method: cssm2, cssm2-msaa and cssm1 (this paper), wil78, end10, gos04, fil09
    /// (the baselines; docs/algorithms.md), or `reference` (the exact CPU ray cast; `render`
    /// then writes ambient + direct x visibility of the opaque surfaces).
    #[arg(long, default_value = "cssm2", value_parser = clap::builder::PossibleValuesParser::new(algo_names()))]
    algo: String,
    #[command(flatten)]
    variant: VariantArgs,
}

#[derive(Args)]
struct VariantArgs {
    /// CSSM2 colour-target format.
    #[arg(long, default_value = "rgba16float", value_parser = ["rgba16float", "rgb10a2unorm", "rgba32float"])]
    format: String,
    /// Override the scene's shadow-map resolution (texels per side).
    #[arg(long)]
    shadow_map_size: Option<u32>,
    /// Override the scene's seed.
    #[arg(long)]
    seed: Option<u32>,
    /// Override the scene's image size, as WIDTHxHEIGHT (e.g. 640x360).
    #[arg(long, value_parser = parse_size)]
    image_size: Option<(u32, u32)>,
    /// CSSM1: number of wavelengths (3 to 16; RGB materials are upsampled by band).
    #[arg(long, default_value_t = 3)]
    wavelengths: u32,
    /// Williams 78: leave translucent casters out instead of rendering them opaque.
    #[arg(long)]
    wil78_ignore_translucent: bool,
    /// Deep shadow map: the fragment budget in list nodes (20 bytes each). Default: 4 per map
    /// texel within the device's storage-binding limit. A frame whose translucent fragments
    /// exceed it fails, saying how many there were.
    #[arg(long, value_name = "NODES")]
    deep_budget: Option<u64>,
    /// CSSM2: let the opaque pass write its depth into the colour target `direct`ly (the
    /// default, measured faster), or copy it there with the paper's full-screen `pass`.
    #[arg(long, default_value = "direct", value_parser = ["pass", "direct"])]
    cssm2_copy: String,
    /// Particles: look the shadow up per `fragment` or per `vertex` (overrides the scene file).
    #[arg(long, value_parser = ["fragment", "vertex"])]
    particle_lighting: Option<String>,
    /// Particles: spread each particle's shadow-map depth over its sphere (0 to 1).
    #[arg(long)]
    depth_spread: Option<f32>,
    /// Fog: `planes` or `raymarch` (overrides the scene file's `[fog]`).
    #[arg(long, value_parser = ["planes", "raymarch"])]
    fog_method: Option<String>,
    /// Fog: number of planes (or ray-march steps).
    #[arg(long)]
    fog_planes: Option<u32>,
    /// Fog: clip each plane to the light's volume (`on`, default) or draw it full screen (`off`).
    #[arg(long, value_parser = ["on", "off"])]
    fog_clip: Option<String>,
    /// Fog: turn the scene's fog off.
    #[arg(long)]
    no_fog: bool,
    /// CSSM2's lookup: the paper's 13 `single`-texel taps, or 13 `bilinear` taps (4 texels each).
    #[arg(long, default_value = "single", value_parser = ["single", "bilinear"])]
    filter: String,
    /// CSSM2's random decisions: one xi `shared` by the three channels (the default: the same
    /// error as the paper's, less hue noise), an `independent` xi per channel (the paper), or a
    /// shared xi `stratified` over texels per surface (measured worse, docs/accuracy.md).
    #[arg(long, default_value = "shared", value_parser = ["independent", "shared", "stratified"])]
    xi: String,
    /// Eq. 4's numerator s in `texels` (the kit's reading), in texture coordinates (`uv`), or
    /// `none` (no jitter).
    #[arg(long, default_value = "texels", value_parser = ["texels", "uv", "none"])]
    jitter: String,
    /// Run the full pipeline: no skipped passes, no culling, no Williams path for scenes without
    /// translucent casters (the planner's shortcuts give the same images; this is to compare).
    #[arg(long)]
    no_plan: bool,
}

impl VariantArgs {
    fn apply(&self, scene: &mut scene::Scene) -> Result<MethodOptions> {
        if let Some(s) = self.shadow_map_size {
            if s == 0 || s > scene::MAX_TEXTURE_SIDE {
                bail!(
                    "--shadow-map-size {s} is outside 1..={}",
                    scene::MAX_TEXTURE_SIDE
                );
            }
            scene.shadow_map_size = s;
        }
        if let Some(seed) = self.seed {
            scene.seed = seed;
        }
        if let Some(size) = self.image_size {
            scene.image_size = size;
        }
        if let Some(l) = &self.particle_lighting {
            scene.particle_lighting = scene::config::parse_particle_lighting(l)?;
        }
        if let Some(d) = self.depth_spread {
            if !(0.0..=1.0).contains(&d) {
                bail!("--depth-spread {d} is outside 0..=1");
            }
            for system in &mut scene.particles {
                system.depth_spread = d;
            }
        }
        if self.no_fog {
            scene.fog = None;
        }
        if let Some(fog) = &mut scene.fog {
            if let Some(m) = &self.fog_method {
                fog.method = if m == "raymarch" {
                    scene::FogMethod::Raymarch
                } else {
                    scene::FogMethod::Planes
                };
            }
            if let Some(n) = self.fog_planes {
                if !(1..=scene::config::MAX_FOG_PLANES).contains(&n) {
                    bail!(
                        "--fog-planes {n} is outside 1..={}",
                        scene::config::MAX_FOG_PLANES
                    );
                }
                fog.planes = n;
            }
            if let Some(c) = &self.fog_clip {
                fog.clip_to_light = c == "on";
            }
        } else if self.fog_method.is_some() || self.fog_planes.is_some() || self.fog_clip.is_some()
        {
            bail!("--fog-method, --fog-planes and --fog-clip need a scene with a `[fog]` table");
        }
        let color_format = match self.format.as_str() {
            "rgb10a2unorm" => wgpu::TextureFormat::Rgb10a2Unorm,
            "rgba32float" => wgpu::TextureFormat::Rgba32Float,
            _ => wgpu::TextureFormat::Rgba16Float,
        };
        Ok(MethodOptions {
            shadow_map_size: scene.shadow_map_size,
            color_format,
            wavelengths: self.wavelengths,
            wil78_ignore_translucent: self.wil78_ignore_translucent,
            deep_budget: self.deep_budget,
            cssm2_copy: if self.cssm2_copy == "direct" {
                methods::Cssm2Copy::Direct
            } else {
                methods::Cssm2Copy::Pass
            },
            filter: if self.filter == "bilinear" {
                methods::Cssm2Filter::Bilinear
            } else {
                methods::Cssm2Filter::Single
            },
            xi: match self.xi.as_str() {
                "shared" => methods::XiMode::Shared,
                "stratified" => methods::XiMode::Stratified,
                _ => methods::XiMode::Independent,
            },
            jitter: match self.jitter.as_str() {
                "uv" => methods::JitterReading::TextureCoordinates,
                "none" => methods::JitterReading::Off,
                _ => methods::JitterReading::Texels,
            },
            plan: !self.no_plan,
        })
    }
}

/// The GPU methods, and the CPU reference.
fn algo_names() -> Vec<&'static str> {
    let mut names = methods::names();
    names.push("reference");
    names
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once('x')
        .ok_or("expected WIDTHxHEIGHT, e.g. 640x360")?;
    let side = |v: &str| match v.trim().parse::<u32>() {
        Ok(n) if (1..=scene::MAX_TEXTURE_SIDE).contains(&n) => Ok(n),
        _ => Err(format!(
            "{v:?} is not a side in 1..={}",
            scene::MAX_TEXTURE_SIDE
        )),
    };
    Ok((side(w)?, side(h)?))
}

/// Every method of the table (`methods::METHODS`), the default of `compare` and `accuracy`.
fn every_method() -> Vec<String> {
    cssm::methods::names()
        .into_iter()
        .map(String::from)
        .collect()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => {
            let default = validate::repo_root().join("scenes/bottles/bottles.toml");
            let default = default.canonicalize().unwrap_or(default);
            eprintln!(
                "cssm: no subcommand; rendering the default scene {}",
                default.display()
            );
            // Exactly `cssm render DEFAULT`, with every default from the flags' definitions.
            let Ok(Cli {
                command: Some(Command::Render { method, out, .. }),
            }) = Cli::try_parse_from(["cssm", "render", "scene.toml"])
            else {
                unreachable!("`cssm render` parses with its defaults")
            };
            run_render(&default, &method, &out)
        }
        Some(Command::Render { scene, method, out }) => run_render(&scene, &method, &out),
        Some(Command::Probe {
            scene,
            points,
            method,
            seeds,
            footprint,
        }) => run_probe(&scene, &points, &method, seeds, footprint),
        Some(Command::Compare {
            scene,
            algos,
            variant,
            seeds,
            out,
        }) => run_compare(&scene, &algos, &variant, seeds, &out),
        Some(Command::Accuracy {
            scene,
            algos,
            variant,
            seeds,
            json,
        }) => run_accuracy(&scene, &algos, &variant, seeds, json),
        Some(Command::Bench {
            scenes,
            algos,
            resolutions,
            variant,
            reps,
            warmup,
            rmse_seeds,
            json,
            plot,
        }) => run_bench(
            &scenes,
            &algos,
            &resolutions,
            &variant,
            &cssm::bench::BenchOptions {
                reps,
                warmup,
                rmse_seeds,
            },
            json,
            plot.as_deref(),
        ),
        Some(Command::Measure {
            study,
            scene,
            variant,
            reps,
            json,
            plot,
        }) => run_measure(&study, &scene, &variant, reps, json, plot.as_deref()),
        Some(Command::Plot {
            scene,
            algos,
            variant,
            seeds,
            out,
        }) => run_plot(&scene, &algos, &variant, seeds, &out),
        Some(Command::Stress { quick, json, out }) => run_stress(quick, json, &out),
        Some(Command::Validate) => run_validate(),
        Some(Command::Wesl { out, user }) => cssm::wesl::write(&out, &user).map(|n| {
            println!(
                "wrote {n} modules of the WESL package `{}` to {} (wesl.toml, shaders/, weslBundle.js, package.json){}",
                cssm::wesl::PACKAGE,
                out.display(),
                if user.is_empty() { String::new() } else { format!(" and {} user module(s) to user/", user.len()) }
            );
        }),
        Some(Command::Generate { name, out }) => run_generate(&name, out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cssm: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn open(
    scene_path: &Path,
    variant: &VariantArgs,
) -> Result<(scene::Scene, MethodOptions, GpuContext)> {
    eprintln!("cssm: loading {}", scene_path.display());
    let start = std::time::Instant::now();
    let mut scene = scene::config::load(scene_path)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    eprintln!(
        "cssm: {} triangles, {} in {load_ms:.0} ms",
        scene.triangle_count(),
        scene::materials::summary(&scene.materials)
    );
    for w in &scene.warnings {
        eprintln!("cssm: warning: {w}");
    }
    scene.load_times.push(("load, total".into(), load_ms));
    let options = variant.apply(&mut scene)?;
    let ctx = GpuContext::new()?;
    eprintln!("cssm: adapter {}", ctx.adapter_summary());
    if ctx.info.backend != wgpu::Backend::Vulkan {
        eprintln!(
            "cssm: note: no Vulkan adapter; running on wgpu's {:?} backend",
            ctx.info.backend
        );
    }
    Ok((scene, options, ctx))
}

fn run_render_reference(scene_path: &Path, method_args: &MethodArgs, out: &Path) -> Result<()> {
    let (scene, options, ctx) = open(scene_path, &method_args.variant)?;
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    // The shading points come from the buffers pass, composed with any method's visibility.
    let any = methods::create("cssm2", &ctx, &gpu_scene, &options)?;
    let pipelines = cssm::accuracy::BufferPipelines::new(&ctx, &gpu_scene, any.as_ref())?;
    let points = cssm::accuracy::shading_points(&ctx, &scene, &gpu_scene, &pipelines)?;
    let start = std::time::Instant::now();
    let reference = cssm::reference::Reference::new(&scene);
    let visibility = cssm::accuracy::reference_visibility(&reference, &points);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let rgb = points.composite(&visibility);
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let lit = out.join("lit_reference.png");
    image_io::write_png(&lit, points.width, points.height, &rgba)?;
    let report = format!(
        "# cssm render report\n\n- scene: `{}`\n- method: reference (CPU ray cast through a BVH, {} shading points in {ms:.0} ms)\n         - image: {}x{}: ambient + direct x visibility of the nearest opaque surface per pixel (no translucent surfaces, particles or fog in view)\n\n## Files\n\n- `{}`\n",
        scene.source.display(),
        points.measured().len(),
        points.width,
        points.height,
        lit.display()
    );
    let report_path = out.join("report.md");
    std::fs::write(&report_path, report)
        .with_context(|| format!("cannot write {}", report_path.display()))?;
    println!("wrote {}", lit.display());
    println!("wrote {}", report_path.display());
    Ok(())
}

fn run_render(scene_path: &Path, method_args: &MethodArgs, out: &Path) -> Result<()> {
    if method_args.algo == "reference" {
        return run_render_reference(scene_path, method_args, out);
    }
    let (scene, options, ctx) = open(scene_path, &method_args.variant)?;
    let start = std::time::Instant::now();
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    ctx.wait("scene upload")?;
    let upload_ms = start.elapsed().as_secs_f64() * 1e3;
    let method = methods::create(&method_args.algo, &ctx, &gpu_scene, &options)?;
    eprintln!(
        "cssm: rendering {} triangles, {}x{} shadow map, {}x{} image with {}",
        scene.triangle_count(),
        scene.shadow_map_size,
        scene.shadow_map_size,
        scene.image_size.0,
        scene.image_size.1,
        method.name()
    );
    eprintln!("cssm: plan: {}", method.plan().summary);
    let start = std::time::Instant::now();
    let output = render::render(&ctx, &scene, &gpu_scene, method.as_ref())?;
    let render_ms = start.elapsed().as_secs_f64() * 1e3;
    let algo = method.name();
    let lit = out.join(format!("lit_{algo}.png"));
    image_io::write_png(&lit, output.width, output.height, &output.image)?;
    let (sw, sh, picture) = method.shadow_map_picture(&ctx)?;
    let map = out.join(format!("shadow_map_{algo}.png"));
    image_io::write_png(&map, sw, sh, &picture)?;

    let mut report = String::new();
    report.push_str(&format!(
        "# cssm render report\n\n- scene: `{}`\n",
        scene.source.display()
    ));
    report.push_str(&format!(
        "- triangles: {} (degenerate dropped: {})\n",
        scene.triangle_count(),
        scene.dropped_degenerate
    ));
    report.push_str(&format!("- adapter: {}\n", ctx.adapter_summary()));
    report.push_str(&format!("- method: {}\n", method.describe()));
    report.push_str(&format!("- plan: {}\n", method.plan().summary));
    report.push_str(&format!(
        "- image: {}x{}, seed {}\n",
        output.width, output.height, scene.seed
    ));
    report.push_str(&format!(
        "- depth bias: constant {:.2e} (light-depth units) plus the receiver plane\n",
        scene.depth_bias(cssm::methods::default_depth_bias(method.as_ref()))
    ));
    report.push_str(&format!(
        "- {}\n",
        scene::materials::summary(&scene.materials)
    ));
    if !scene.warnings.is_empty() {
        report.push_str("\n## Material warnings\n\n");
        for w in &scene.warnings {
            report.push_str(&format!("- {w}\n"));
        }
    }
    report.push_str("\n## Wall-clock times (CPU clock)\n\n| stage | ms |\n|---|---|\n");
    for (stage, ms) in &scene.load_times {
        report.push_str(&format!("| {stage} | {ms:.1} |\n"));
    }
    report.push_str(&format!("| GPU upload | {upload_ms:.1} |\n"));
    report.push_str(&format!(
        "| render (pipelines, shadow passes, camera pass, readback) | {render_ms:.1} |\n"
    ));
    report.push_str(&format!(
        "\n## Pass times ({})\n\nOne frame, not a benchmark: single run, no warm-up.\n\n| pass | ms |\n|---|---|\n",
        if output.gpu_timestamps { "GPU timestamp queries" } else { "CPU clock around submit + wait" }
    ));
    for (name, ms) in &output.timings {
        report.push_str(&format!("| {name} | {ms:.3} |\n"));
    }
    report.push_str(&format!(
        "\n## Files\n\n- `{}`\n- `{}`\n",
        lit.display(),
        map.display()
    ));
    let report_path = out.join("report.md");
    std::fs::write(&report_path, &report)
        .with_context(|| format!("cannot write {}", report_path.display()))?;
    println!("wrote {}", lit.display());
    println!("wrote {}", map.display());
    println!("wrote {}", report_path.display());
    for (name, ms) in &output.timings {
        println!("  {name}: {ms:.3} ms");
    }
    Ok(())
}

fn run_probe(
    scene_path: &Path,
    points_path: &Path,
    method_args: &MethodArgs,
    seeds: u32,
    footprint: f32,
) -> Result<()> {
    let mut points = probe::read_points(points_path)?;
    if method_args.algo == "reference" {
        let mut scene = scene::config::load(scene_path)?;
        method_args.variant.apply(&mut scene)?;
        let reference = cssm::reference::Reference::new(&scene);
        let at: Vec<glam::Vec3> = points.iter().map(|p| p.position).collect();
        let mean = reference.visibility_many(&at);
        let result = probe::ProbeResult {
            std_dev: vec![glam::Vec3::ZERO; at.len()],
            points: at,
            mean,
            seeds: 1,
        };
        print!("{}", result.to_csv());
        return Ok(());
    }
    let (scene, options, ctx) = open(scene_path, &method_args.variant)?;
    if points.iter().any(|p| p.normal.is_none()) {
        let reference = cssm::reference::Reference::new(&scene);
        let (filled, missing) = probe::fill_normals(&reference, &mut points);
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
    let method = methods::create(&method_args.algo, &ctx, &gpu_scene, &options)?;
    eprintln!(
        "cssm: probing {} points over {seeds} seed(s) with {}",
        points.len(),
        method.name()
    );
    let result = probe::probe(
        &ctx,
        &scene,
        &gpu_scene,
        method.as_ref(),
        &points,
        &probe::ProbeOptions {
            seeds,
            footprint_texels: footprint,
        },
    )?;
    print!("{}", result.to_csv());
    Ok(())
}

fn run_compare(
    scene_path: &Path,
    algos: &[String],
    variant: &VariantArgs,
    seeds: u32,
    out: &Path,
) -> Result<()> {
    for a in algos {
        methods::spec(a).map_err(|e| anyhow::anyhow!("--algos: {e}"))?;
    }
    let (scene, options, ctx) = open(scene_path, variant)?;
    let comparison = cssm::compare::compare(&ctx, &scene, algos, &options, seeds)?;
    let png = out.join("compare.png");
    image_io::write_png(&png, comparison.width, comparison.height, &comparison.image)?;
    let md = out.join("compare.md");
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

fn run_accuracy(
    scene_path: &Path,
    algos: &[String],
    variant: &VariantArgs,
    seeds: u32,
    json: bool,
) -> Result<()> {
    for a in algos {
        methods::spec(a).map_err(|e| anyhow::anyhow!("--algos: {e}"))?;
    }
    let (scene, options, ctx) = open(scene_path, variant)?;
    let gpu_scene = GpuScene::upload(&ctx, &scene)?;
    let start = std::time::Instant::now();
    let reference = cssm::reference::Reference::new(&scene);
    let mut records = Vec::new();
    let mut points = None;
    let mut exact = Vec::new();
    for algo in algos {
        let method = methods::create(algo, &ctx, &gpu_scene, &options)?;
        if points.is_none() {
            let pipelines =
                cssm::accuracy::BufferPipelines::new(&ctx, &gpu_scene, method.as_ref())?;
            let p = cssm::accuracy::shading_points(&ctx, &scene, &gpu_scene, &pipelines)?;
            exact = cssm::accuracy::reference_visibility(&reference, &p);
            eprintln!(
                "cssm: reference at {} shading points in {:.0} ms",
                p.measured().len(),
                start.elapsed().as_secs_f64() * 1e3
            );
            points = Some(p);
        }
        eprintln!("cssm: accuracy of {algo} over {seeds} seed(s)");
        records.push(cssm::accuracy::evaluate(
            &ctx,
            &scene,
            &gpu_scene,
            method.as_ref(),
            points.as_ref().unwrap(),
            &exact,
            seeds,
        )?);
    }
    if json {
        for r in &records {
            println!("{}", serde_json::to_string(r)?);
        }
    } else {
        println!(
            "scene {}, {}x{} image, {}x{} map, adapter {}\n",
            scene.source.display(),
            scene.image_size.0,
            scene.image_size.1,
            scene.shadow_map_size,
            scene.shadow_map_size,
            ctx.adapter_summary()
        );
        print!("{}", cssm::accuracy::table(&records, seeds));
    }
    Ok(())
}

fn run_bench(
    scene_paths: &[PathBuf],
    algos: &[String],
    resolutions: &[u32],
    variant: &VariantArgs,
    options: &cssm::bench::BenchOptions,
    json: bool,
    plot: Option<&Path>,
) -> Result<()> {
    for a in algos {
        methods::spec(a).map_err(|e| anyhow::anyhow!("--algos: {e}"))?;
    }
    if options.reps == 0 {
        bail!("--reps must be at least 1");
    }
    let ctx = GpuContext::new()?;
    eprintln!("cssm: adapter {}", ctx.adapter_summary());
    let mut scenes = Vec::new();
    for path in scene_paths {
        eprintln!("cssm: loading {}", path.display());
        let mut scene = scene::config::load(path)?;
        let options = variant.apply(&mut scene)?;
        scenes.push((scene, options));
    }
    let rows: u64 = scenes
        .iter()
        .map(|_| {
            (resolutions.len().max(1) * algos.len()) as u64 * (options.reps + options.warmup) as u64
        })
        .sum();
    let progress = indicatif::ProgressBar::new(rows).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {elapsed} [{msg}]")
            .expect("progress template"),
    );
    let mut records = Vec::new();
    for (scene, method_options) in &scenes {
        let own = [scene.shadow_map_size];
        let resolutions = if resolutions.is_empty() {
            &own[..]
        } else {
            resolutions
        };
        for &r in resolutions {
            if r == 0 || r > ctx.device.limits().max_texture_dimension_2d {
                bail!(
                    "--resolutions: {r} is outside 1..={}",
                    ctx.device.limits().max_texture_dimension_2d
                );
            }
        }
        records.extend(cssm::bench::bench_scene(
            &ctx,
            scene,
            algos,
            resolutions,
            method_options,
            options,
            &progress,
        )?);
    }
    progress.finish_and_clear();
    if json {
        for r in &records {
            println!("{}", serde_json::to_string(r)?);
        }
    } else {
        let (w, h) = scenes[0].0.image_size;
        println!(
            "adapter {}; image {w}x{h}; median of {} repetitions after {} warm-up; GPU timestamps\n",
            ctx.adapter_summary(),
            options.reps,
            options.warmup
        );
        print!("{}", cssm::bench::table(&records));
    }
    if let Some(path) = plot {
        let (w, h) = scenes[0].0.image_size;
        let note = format!("cssm bench, {w}x{h}, {}", ctx.info.name);
        cssm::bench::plot(&records, &note).write(path)?;
        eprintln!("cssm: wrote {}", path.display());
    }
    Ok(())
}

fn run_plot(
    scene_path: &Path,
    algos: &[String],
    variant: &VariantArgs,
    seeds: u32,
    out: &Path,
) -> Result<()> {
    if seeds < 2 {
        bail!("--seeds must be at least 2 (noise is a spread over seeds)");
    }
    for a in algos {
        methods::spec(a)?;
    }
    let (scene, _, ctx) = open(scene_path, variant)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    for path in cssm::diagnostics::plot_all(&ctx, &scene, out, algos, seeds)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn run_measure(
    study: &str,
    scene_path: &Path,
    variant: &VariantArgs,
    reps: u32,
    json: bool,
    plot: Option<&Path>,
) -> Result<()> {
    if reps < 2 {
        bail!("--reps must be at least 2 (noise is a spread over frames)");
    }
    if plot.is_some() && study != "temporal" {
        bail!("--plot is for `measure temporal`");
    }
    let (scene, _, ctx) = open(scene_path, variant)?;
    let (w, h) = scene.image_size;
    let head = format!(
        "{}, {w}x{h} image, {}^2 map, cssm2, {reps} frames per case, adapter {}\n",
        scene.source.display(),
        scene.shadow_map_size,
        ctx.adapter_summary()
    );
    match study {
        "particles" => {
            let rows = cssm::measure::particles(&ctx, &scene, reps)?;
            if json {
                print_json(&rows)?;
            } else {
                println!("{head}\n| lookup | depth spread | apply ms | noise in particle pixels | banding through the smoke |\n|---|---|---|---|---|");
                for r in &rows {
                    println!(
                        "| {} | {} | {:.1} | {:.4} | {:.4} |",
                        r.lighting, r.depth_spread, r.apply_ms, r.particle_noise, r.banding
                    );
                }
            }
        }
        "jitter" | "variants" => {
            let rows = if study == "jitter" {
                cssm::variants::jitter(&ctx, &scene, reps)?
            } else {
                cssm::variants::variants(&ctx, &scene, reps)?
            };
            if json {
                print_json(&rows)?;
            } else {
                // Blockiness is the jitter study's measure.
                let jitter = study == "jitter";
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
        }
        "temporal" => {
            let rows = cssm::variants::temporal(&ctx, &scene, reps)?;
            if json {
                print_json(&rows)?;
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
            if let Some(path) = plot {
                let note = format!(
                    "cssm measure temporal {}, {}",
                    scene.source.display(),
                    ctx.info.name
                );
                cssm::variants::temporal_chart(&rows, &note).write(path)?;
                eprintln!("cssm: wrote {}", path.display());
            }
        }
        _ => {
            let rows = cssm::measure::fog(&ctx, &scene, reps)?;
            if json {
                print_json(&rows)?;
            } else {
                println!("{head}\n| fog | planes / steps | clipped to the light | apply ms | RMSE per frame | error of the mean (banding) | noise |\n|---|---|---|---|---|---|---|");
                for r in &rows {
                    println!(
                        "| {} | {} | {} | {:.1} | {:.4} | {:.4} | {:.4} |",
                        r.method,
                        r.count,
                        r.clip_to_light,
                        r.apply_ms,
                        r.rmse,
                        r.mean_error,
                        r.noise
                    );
                }
            }
        }
    }
    Ok(())
}

fn run_stress(quick: bool, json: bool, out: &Path) -> Result<()> {
    let ctx = GpuContext::new()?;
    eprintln!("cssm: adapter {}", ctx.adapter_summary());
    let rows = cssm::stress::sweep(&ctx, out, quick, |i, n, what| {
        eprintln!("cssm: stress cell {}/{n}: {what}", i + 1);
    });
    if json {
        print_json(&rows)?;
    } else {
        println!(
            "adapter {}; {} seeds per cell; safe: acne and leak <= {}, stack error <= {} standard errors, no NaN/inf\n",
            ctx.adapter_summary(),
            16,
            cssm::stress::ACNE_LEAK_LIMIT,
            cssm::stress::STACK_LIMIT_SE
        );
        print!("{}", cssm::stress::table(&rows));
    }
    Ok(())
}

/// One JSON record per line (`--json`).
fn print_json<T: serde::Serialize>(rows: &[T]) -> Result<()> {
    for r in rows {
        println!("{}", serde_json::to_string(r)?);
    }
    Ok(())
}

fn run_generate(name: &str, out: Option<PathBuf>) -> Result<()> {
    let generator = cssm::generate::find(name)?;
    let out = out.unwrap_or_else(|| {
        if generator.committed {
            validate::repo_root().join("scenes").join(name)
        } else {
            PathBuf::from("out").join(name)
        }
    });
    eprintln!(
        "cssm: generating {name} ({}) into {}",
        generator.about,
        out.display()
    );
    cssm::generate::generate(name, &out)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn run_validate() -> Result<()> {
    let root = validate::repo_root();
    let tint = match validate::tint_available(&root) {
        Ok(()) => {
            let scratch =
                std::env::temp_dir().join(format!("cssm-validate-{}", std::process::id()));
            let reports = validate::tint_check_all(&root, &scratch);
            let _ = std::fs::remove_dir_all(&scratch);
            Some(reports?)
        }
        Err(why) => {
            eprintln!("cssm: Tint check skipped: {why}");
            None
        }
    };
    let mut failed = 0;
    for (name, composed) in validate::all_composed()? {
        let naga = validate::naga_check_composed(&composed);
        let naga_word = match &naga {
            Ok(r) => format!(
                "naga ok ({} entry points, {} backend outputs)",
                r.entry_points.len(),
                r.outputs.len()
            ),
            Err(_) => "naga FAILED".into(),
        };
        let tint_report = tint
            .as_ref()
            .and_then(|t| t.iter().find(|r| r.name == name));
        let tint_errors: Vec<String> = tint_report
            .map(|r| {
                r.errors()
                    .map(|m| format!("{}: {}", m.location, m.message))
                    .collect()
            })
            .unwrap_or_default();
        let tint_word = match (&tint, tint_errors.is_empty()) {
            (None, _) => "tint skipped",
            (Some(_), true) => "tint ok",
            (Some(_), false) => "tint FAILED",
        };
        let ok = naga.is_ok() && tint_errors.is_empty();
        if !ok {
            failed += 1;
        }
        println!(
            "{} {name:<32} {naga_word}; {tint_word}",
            if ok { "ok  " } else { "FAIL" }
        );
        if let Err(e) = naga {
            println!("     {e:#}");
        }
        for e in tint_errors {
            println!("     {e}");
        }
    }
    if failed > 0 {
        bail!("{failed} module(s) failed validation");
    }
    Ok(())
}
