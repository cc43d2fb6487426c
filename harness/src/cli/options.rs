//! Flags several subcommands share: the method (`--algo`, from the method table), the scene and
//! method overrides (`SceneArgs`), and opening a scene on the GPU.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use clap::builder::{PossibleValue, PossibleValuesParser};
use clap::Args;

use crate::gpu::GpuContext;
use crate::methods::{
    self, ColorFormat, Cssm2Copy, Cssm2Filter, CutoutTest, JitterReading, MethodOptions, XiMode,
};
use crate::scene::{self, FogMethod, ParticleLighting};

/// The CPU ray cast, accepted where a command can run it in place of a GPU method.
pub const REFERENCE: &str = "reference";

/// `--algo`'s values: every row of the method table (with its label as help), and `reference`
/// where the command can run the CPU ray cast.
pub fn method_parser(with_reference: bool) -> PossibleValuesParser {
    let mut values: Vec<PossibleValue> = methods::METHODS
        .iter()
        .map(|m| PossibleValue::new(m.name).help(m.label))
        .collect();
    values.push(PossibleValue::new(methods::auto::AUTO).help(
        "the method the scene needs: Williams 78 without translucent casters in the light's \
         frustum, else the exact deep map where it fits --memory-budget with short lists, else \
         CSSM2 (docs/algorithms.md)",
    ));
    if with_reference {
        values.push(PossibleValue::new(REFERENCE).help("the exact CPU ray cast (BVH)"));
    }
    PossibleValuesParser::new(values)
}

/// Every method of the table, the default of `compare` and `accuracy` (not `auto`, which is
/// one of them).
pub fn every_method() -> Vec<String> {
    methods::names().into_iter().map(String::from).collect()
}

#[derive(Args)]
pub struct MethodArgs {
    /// Shadow method (docs/algorithms.md), or `reference` (the exact CPU ray cast; `render`
    /// then writes ambient + direct x visibility of the opaque surfaces).
    #[arg(long, default_value = "cssm2", value_parser = method_parser(true))]
    pub algo: String,
    #[command(flatten)]
    pub scene: SceneArgs,
}

/// Comma-separated methods of the table.
#[derive(Args)]
pub struct AlgosArgs {
    /// Comma-separated methods (docs/algorithms.md).
    #[arg(long, value_delimiter = ',', default_values_t = every_method(), value_parser = method_parser(false))]
    pub algos: Vec<String>,
}

/// A scene, the methods to run on it and the overrides (`accuracy`, `compare`).
#[derive(Args)]
pub struct MethodsOnScene {
    /// A scene file (.toml) or a bare .obj, .gltf or .glb.
    pub scene: PathBuf,
    #[command(flatten)]
    pub algos: AlgosArgs,
    #[command(flatten)]
    pub options: SceneArgs,
}

/// `on` or `off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    On,
    Off,
}

/// Overrides of the scene file and the method options.
#[derive(Args)]
pub struct SceneArgs {
    /// CSSM2 colour-target format.
    #[arg(long, value_enum, default_value_t = ColorFormat::Rgba16Float)]
    pub format: ColorFormat,
    /// Override the scene's shadow-map resolution (texels per side).
    #[arg(long)]
    pub shadow_map_size: Option<u32>,
    /// Override the scene's seed.
    #[arg(long)]
    pub seed: Option<u32>,
    /// Override the scene's image size, as WIDTHxHEIGHT (e.g. 640x360).
    #[arg(long, value_parser = parse_size)]
    pub image_size: Option<(u32, u32)>,
    /// CSSM1: number of wavelengths (3 to 16; RGB materials are upsampled by band).
    #[arg(long, default_value_t = 3)]
    pub wavelengths: u32,
    /// Williams 78: leave translucent casters out instead of rendering them opaque.
    #[arg(long)]
    pub wil78_ignore_translucent: bool,
    /// Deep shadow map: the fragment budget in list nodes (20 bytes each). Default: 4 per map
    /// texel within the device's storage-binding limit. A frame whose translucent fragments
    /// exceed it fails, saying how many there were.
    #[arg(long, value_name = "NODES")]
    pub deep_budget: Option<u64>,
    /// CSSM2: let the opaque pass write its depth into the colour target `direct`ly (the
    /// default, measured faster), or copy it there with the paper's full-screen `pass`.
    #[arg(long, value_enum, default_value_t = Cssm2Copy::Direct)]
    pub cssm2_copy: Cssm2Copy,
    /// Particles: look the shadow up per `fragment` or per `vertex` (overrides the scene file).
    #[arg(long, value_enum)]
    pub particle_lighting: Option<ParticleLighting>,
    /// Particles: spread each particle's shadow-map depth over its sphere (0 to 1).
    #[arg(long)]
    pub depth_spread: Option<f32>,
    /// Fog: `planes` or `raymarch` (overrides the scene file's `[fog]`).
    #[arg(long, value_enum)]
    pub fog_method: Option<FogMethod>,
    /// Fog: number of planes (or ray-march steps).
    #[arg(long)]
    pub fog_planes: Option<u32>,
    /// Fog: clip each plane to the light's volume (`on`, default) or draw it full screen (`off`).
    #[arg(long, value_enum)]
    pub fog_clip: Option<Switch>,
    /// Fog: turn the scene's fog off.
    #[arg(long)]
    pub no_fog: bool,
    /// CSSM2's lookup: the paper's 13 `single`-texel taps, or 13 `bilinear` taps (4 texels each).
    #[arg(long, value_enum, default_value_t = Cssm2Filter::Single)]
    pub filter: Cssm2Filter,
    /// CSSM2's random decisions: one xi `shared` by the three channels (the default: the same
    /// error as the paper's, less hue noise), an `independent` xi per channel (the paper), a
    /// shared xi `stratified` over texels per surface (measured worse), or `golden`: each
    /// texel's xi rotated per frame by the golden ratio, for accumulation (docs/accuracy.md).
    #[arg(long, value_enum, default_value_t = XiMode::Shared)]
    pub xi: XiMode,
    /// Eq. 4's numerator s in `texels` (the kit's reading), in texture coordinates (`uv`), or
    /// `none` (no jitter).
    #[arg(long, value_enum, default_value_t = JitterReading::Texels)]
    pub jitter: JitterReading,
    /// Run the full pipeline: no skipped passes, no culling, no Williams path for scenes without
    /// translucent casters (the planner's shortcuts give the same images; this is to compare).
    #[arg(long)]
    pub no_plan: bool,
    /// `--algo auto`: the most memory the deep map may take, in MiB (default: half of the
    /// device's storage-binding limit); a scene whose translucent fragments need more gets CSSM2.
    #[arg(long, value_name = "MIB", value_parser = clap::value_parser!(u64).range(1..))]
    pub memory_budget: Option<u64>,
    /// Cut-out casters' alpha test (binary coverage where sampled, drawn in the opaque pass):
    /// `level0` of the coverage texture against 0.5 (the default: no noise, the lowest error
    /// measured; regular patterns finer than the map alias), the sampler's `mip` level against
    /// 0.5 (leaves vanish at distance), `hashed` (the mip's coverage against a hash: unbiased,
    /// noisy), or by `footprint` (level 0 where the map is as fine as the texture, hashed where
    /// it is coarser); docs/materials.md.
    #[arg(long, value_enum, default_value_t = CutoutTest::Level0)]
    pub cutout_test: CutoutTest,
    /// CSSM2's lookups that skip: tiles of this many texels per side that no stochastic caster
    /// reaches take 9-tap PCF of the opaque depth (32, 64 or 128; 0: always 13 taps).
    #[arg(long, value_name = "TEXELS", default_value_t = crate::methods::options::DEFAULT_TILE_TEXELS)]
    pub tiles: u32,
    /// CSSM2's tap pattern scaled by this factor (`CSSM2_TAP_SCALE`; 1: the paper's, taps up to
    /// 7 texels out): smaller blurs less and is noisier per frame, for a history that averages
    /// the noise over frames (`cssm temporal --history reproject`); at most 4.
    #[arg(long, value_name = "SCALE", default_value_t = 1.0)]
    pub tap_scale: f32,
}

impl SceneArgs {
    /// Applies the scene overrides to `scene` and returns the method options.
    pub fn apply(&self, scene: &mut scene::Scene) -> Result<MethodOptions> {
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
        if let Some(l) = self.particle_lighting {
            scene.particle_lighting = l;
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
            if let Some(m) = self.fog_method {
                fog.method = m;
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
            if let Some(c) = self.fog_clip {
                fog.clip_to_light = c == Switch::On;
            }
        } else if self.fog_method.is_some() || self.fog_planes.is_some() || self.fog_clip.is_some()
        {
            bail!("--fog-method, --fog-planes and --fog-clip need a scene with a `[fog]` table");
        }
        Ok(MethodOptions {
            shadow_map_size: scene.shadow_map_size,
            color_format: self.format.texture_format(),
            wavelengths: self.wavelengths,
            wil78_ignore_translucent: self.wil78_ignore_translucent,
            deep_budget: self.deep_budget,
            cssm2_copy: self.cssm2_copy,
            filter: self.filter,
            xi: self.xi,
            jitter: self.jitter,
            memory_budget: self.memory_budget.map(|mib| mib * 1024 * 1024),
            plan: !self.no_plan,
            cutout_test: self.cutout_test,
            tile_texels: self.tiles,
            tap_scale: self.tap_scale,
        })
    }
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

/// The GPU, with a line naming the adapter (and the fallback, when it is not Vulkan).
pub fn gpu() -> Result<GpuContext> {
    let ctx = GpuContext::new()?;
    eprintln!("cssm: adapter {}", ctx.adapter_summary());
    if ctx.info.backend != wgpu::Backend::Vulkan {
        eprintln!(
            "cssm: note: no Vulkan adapter; running on wgpu's {:?} backend",
            ctx.info.backend
        );
    }
    Ok(ctx)
}

/// Loads a scene with the overrides applied, with a load summary line and its warnings.
pub fn load(scene_path: &Path, args: &SceneArgs) -> Result<(scene::Scene, MethodOptions)> {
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
    let options = args.apply(&mut scene)?;
    Ok((scene, options))
}

/// `load`, then the GPU.
pub fn open(
    scene_path: &Path,
    args: &SceneArgs,
) -> Result<(scene::Scene, MethodOptions, GpuContext)> {
    let (scene, options) = load(scene_path, args)?;
    Ok((scene, options, gpu()?))
}

/// One JSON record per line (`--json`).
pub fn print_json<T: serde::Serialize>(rows: &[T]) -> Result<()> {
    for r in rows {
        println!("{}", serde_json::to_string(r)?);
    }
    Ok(())
}
