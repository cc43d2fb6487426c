//! Shadow methods. Each renders its shadow data from the shared `GpuScene` through the caster
//! passes (casters.rs) and exposes its kit visibility module (`visibility_*.wgsl`) with the bind
//! group it reads at the receivers' shadow group, so every receiver (lit surfaces, particles, fog
//! planes, probes) takes every method without a file per pair. `METHODS` is the one table of
//! methods: the CLI, `compare` and the tests read it.

pub mod cssm1;
pub mod cssm2;
pub mod deep;
pub mod pcf_depth;
pub mod tinted;

use anyhow::{bail, Result};

use crate::casters::{ShadowLight, SHADOW_DEPTH_FORMAT};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{self, GpuScene};
use crate::mirror::Mirror;

/// The receivers' shadow group (`@group(3)` of every visibility_*.wgsl).
pub const SHADOW_GROUP: u32 = 3;

/// Stages a visibility group is visible to: every receiver kind (vertex-lit particles,
/// fragment-lit surfaces, compute probes).
pub const RECEIVER_STAGES: wgpu::ShaderStages = wgpu::ShaderStages::all();

/// What a method hands to the receivers: its visibility module, the group it reads, and the
/// values of its pipeline-overridable constants (every receiver's pipelines set them).
pub struct Visibility {
    /// Kit name of the visibility module, concatenated before the receiver.
    pub module: &'static str,
    pub layout: wgpu::BindGroupLayout,
    pub group: wgpu::BindGroup,
    /// (override name, value) of the visibility module's `override` constants.
    pub constants: Vec<(&'static str, f64)>,
}

impl Visibility {
    /// Builds the layout and group from (layout entry, resource) pairs, numbered from 0.
    pub fn new(
        ctx: &GpuContext,
        module: &'static str,
        entries: Vec<(wgpu::BindingType, wgpu::BindingResource<'_>)>,
    ) -> Result<Self> {
        let (layout, group) = numbered_group(
            ctx,
            &format!("shadow group of {module}"),
            RECEIVER_STAGES,
            entries,
        )?;
        Ok(Self {
            module,
            layout,
            group,
            constants: Vec::new(),
        })
    }

    /// The compilation options of a receiver's stages.
    pub fn compilation_options(&self) -> wgpu::PipelineCompilationOptions<'_> {
        wgpu::PipelineCompilationOptions {
            constants: &self.constants,
            ..Default::default()
        }
    }
}

/// A bind group layout and its group from (layout type, resource) pairs bound at 0, 1, ...,
/// visible to `stages`; wgpu errors name `label`.
pub fn numbered_group(
    ctx: &GpuContext,
    label: &str,
    stages: wgpu::ShaderStages,
    entries: Vec<(wgpu::BindingType, wgpu::BindingResource<'_>)>,
) -> Result<(wgpu::BindGroupLayout, wgpu::BindGroup)> {
    ctx.checked(label, || {
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = entries
            .iter()
            .enumerate()
            .map(|(i, (ty, _))| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: stages,
                ty: *ty,
                count: None,
            })
            .collect();
        let layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &layout_entries,
            });
        let resources: Vec<wgpu::BindingResource> = entries.into_iter().map(|(_, r)| r).collect();
        let group = gpu_scene::bind_group(&ctx.device, label, &layout, &resources);
        (layout, group)
    })
}

/// A shadow method: generates its shadow data and is looked up through its visibility module.
pub trait ShadowMethod {
    /// The `--algo` name.
    fn name(&self) -> &'static str;
    /// Renders the shadow data for this light and seed. Passes are timed into `timer`.
    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()>;
    /// The visibility module and its bound resources (valid after `generate`).
    fn visibility(&self) -> &Visibility;
    /// The shadow map as an image (Figure 2, right): width, height, RGBA8 sRGB.
    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)>;
    /// One line about the resources, for reports (format, size, bytes per texel).
    fn describe(&self) -> String;
    /// What the planner decided for this scene.
    fn plan(&self) -> &Plan;
    /// The largest rounding of a stored depth in [0.5, 1] (light-depth units): what the constant
    /// depth bias must cover (`default_depth_bias`).
    fn depth_step(&self) -> f32;
}

/// One step of a 32-bit float depth near 1 (Depth32Float, Rgba32Float).
pub const FLOAT32_DEPTH_STEP: f32 = 1.0 / 16_777_216.0;

/// The constant depth bias a method gets unless the scene sets `[shadow] depth_bias`: two steps
/// of its stored depth (rounding on both sides of the compare), and at least 2^-16 for the f32
/// formats, whose receivers' depths differ from the rasteriser's by more than a step (a
/// different order of operations). Measured by `cssm stress` (docs/stability.md): one Rgba16Float
/// step is the least that shows no acne, a quarter of it self-shadows half the taps.
pub fn default_depth_bias(method: &dyn ShadowMethod) -> f32 {
    depth_bias_for_step(method.depth_step())
}

/// `default_depth_bias` for a method whose stored depths round by `step`.
pub fn depth_bias_for_step(step: f32) -> f32 {
    (2.0 * step).max(1.0 / 65_536.0)
}

/// The planner's decision for one method and scene (`MethodOptions::plan`).
#[derive(Clone, Debug)]
pub struct Plan {
    /// False: the full pipeline (`--no-plan`).
    pub enabled: bool,
    /// One line for reports: the passes that run and what was skipped.
    pub summary: String,
}

impl Plan {
    /// The plan of a method that runs `passes` on `scene` (the names of the passes that will run).
    pub fn new(options: &MethodOptions, scene: &GpuScene, name: &str, passes: &[&str]) -> Self {
        let summary = if options.plan {
            let mut s = format!("{name}: {}", passes.join(", "));
            if !scene.has_opaque() {
                s.push_str("; no opaque casters: no depth pass");
            }
            if scene.particles.is_empty() {
                s.push_str("; no particle passes");
            }
            s.push_str("; casters outside the light's frustum culled");
            s
        } else {
            format!("{name}: full pipeline (--no-plan): {}", passes.join(", "))
        };
        Self {
            enabled: options.plan,
            summary,
        }
    }
}

/// A method whose scene lets the planner replace it by another: a scene without translucent
/// casters needs no stochastic map, so every method reduces to a Williams shadow map, filtered
/// by hardware PCF (the 13-tap filter only averages stochastic noise, which such a map has none
/// of). It keeps its own name in reports.
struct Planned {
    name: &'static str,
    inner: Box<dyn ShadowMethod>,
    plan: Plan,
}

impl ShadowMethod for Planned {
    fn name(&self) -> &'static str {
        self.name
    }
    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.inner.generate(ctx, scene, light, seed, timer)
    }
    fn visibility(&self) -> &Visibility {
        self.inner.visibility()
    }
    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        self.inner.shadow_map_picture(ctx)
    }
    fn describe(&self) -> String {
        format!(
            "{} (the Williams path: {})",
            self.name,
            self.inner.describe()
        )
    }
    fn plan(&self) -> &Plan {
        &self.plan
    }
    fn depth_step(&self) -> f32 {
        self.inner.depth_step()
    }
}

/// Options that select a method's variant.
#[derive(Clone, Debug)]
pub struct MethodOptions {
    pub shadow_map_size: u32,
    /// CSSM2 colour-target format.
    pub color_format: wgpu::TextureFormat,
    /// CSSM1 wavelength count (3 to cssm1::MAX_WAVELENGTHS).
    pub wavelengths: u32,
    /// Williams 78: leave translucent casters out (by default they cast opaque shadows).
    pub wil78_ignore_translucent: bool,
    /// CSSM2: how the opaque depth reaches the colour target.
    pub cssm2_copy: Cssm2Copy,
    /// CSSM2's lookup filter (`CSSM2_FILTER` of cssm2_lookup.wgsl): the paper's single taps or
    /// bilinear taps.
    pub filter: Cssm2Filter,
    /// CSSM2's xi (`CSSM2_XI` of cssm2_translucent.wgsl): independent per channel or shared.
    pub xi: XiMode,
    /// How eq. 4 reads s (`CSSM_JITTER` of shadow_jitter.wgsl).
    pub jitter: JitterReading,
    /// The deep shadow map's fragment budget in list nodes (`--deep-budget`); None: 4 per texel
    /// within the device's storage-binding limit.
    pub deep_budget: Option<u64>,
    /// Run the planner's shortcuts (`plan`): passes the scene does not need are skipped, casters
    /// outside the light's frustum are not drawn, a scene without translucent casters takes the
    /// Williams path. False (`--no-plan`): the full pipeline, for comparison.
    pub plan: bool,
}

/// CSSM2's lookup taps: the paper's 13 single texels, or 13 bilinear taps of 4 texels each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cssm2Filter {
    Single = 0,
    Bilinear = 1,
}

/// CSSM2's random decisions: one xi per channel (the paper), or one shared by the three (the
/// default: the same error, less hue noise on every sample scene, docs/accuracy.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XiMode {
    Independent = 0,
    Shared = 1,
    /// One shared xi stratified over texels per caster surface (R2 dither, rotated per surface).
    Stratified = 2,
}

/// Eq. 4's numerator: s in texels (the kit's reading), in texture coordinates, or no jitter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JitterReading {
    Texels = 0,
    TextureCoordinates = 1,
    Off = 2,
}

/// CSSM2 steps 5-6: copy the opaque depth into the colour target with a full-screen pass, or
/// have the opaque pass write it there directly (cssm2_opaque_color.wgsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cssm2Copy {
    Pass,
    Direct,
}

impl Default for MethodOptions {
    fn default() -> Self {
        Self {
            shadow_map_size: 1024,
            color_format: wgpu::TextureFormat::Rgba16Float,
            wavelengths: 3,
            wil78_ignore_translucent: false,
            cssm2_copy: Cssm2Copy::Direct,
            filter: Cssm2Filter::Single,
            xi: XiMode::Shared,
            jitter: JitterReading::Texels,
            deep_budget: None,
            plan: true,
        }
    }
}

/// One row of the method table.
pub struct MethodSpec {
    /// The `--algo` name.
    pub name: &'static str,
    /// Who and what, for picture labels.
    pub label: &'static str,
    /// The options of `MethodOptions` it reads (besides the map size).
    pub variants: &'static [&'static str],
    /// Its shadow-map passes, in order (docs/algorithms.md describes each).
    pub passes: &'static [&'static str],
    pub create: fn(&GpuContext, &GpuScene, &MethodOptions) -> Result<Box<dyn ShadowMethod>>,
}

/// Every method, in the order `compare` shows them.
pub const METHODS: &[MethodSpec] = &[
    MethodSpec {
        name: "cssm2",
        label: "CSSM2 (McGuire & Enderton 2011)",
        variants: &["--format"],
        passes: &["opaque depth", "copy depth", "translucent (MIN blend)"],
        create: |ctx, scene, o| Ok(Box::new(cssm2::Cssm2::new(ctx, scene, o, false)?)),
    },
    MethodSpec {
        name: "cssm1",
        label: "CSSM1: one map per wavelength",
        variants: &["--wavelengths"],
        passes: &["per wavelength: opaque depth + stochastic depth"],
        create: |ctx, scene, o| Ok(Box::new(cssm1::Cssm1::new(ctx, scene, o)?)),
    },
    MethodSpec {
        name: "wil78",
        label: "Williams 1978: glass is opaque",
        variants: &["--wil78-ignore-translucent"],
        passes: &["depth (translucent casters as opaque)"],
        create: |ctx, scene, o| {
            Ok(Box::new(pcf_depth::PcfDepth::new(
                ctx,
                scene,
                o,
                pcf_depth::Variant::Wil78,
            )?))
        },
    },
    MethodSpec {
        name: "end10",
        label: "Enderton 2010: no colour",
        variants: &[],
        passes: &["opaque depth + stochastic depth (mean t)"],
        create: |ctx, scene, o| {
            Ok(Box::new(pcf_depth::PcfDepth::new(
                ctx,
                scene,
                o,
                pcf_depth::Variant::End10,
            )?))
        },
    },
    MethodSpec {
        name: "gos04",
        label: "Gosselin 2004: colour regardless of depth",
        variants: &[],
        passes: &["opaque depth", "transmittance product (no depth test)"],
        create: |ctx, scene, o| {
            Ok(Box::new(tinted::Tinted::new(
                ctx,
                scene,
                o,
                tinted::Variant::Gos04,
            )?))
        },
    },
    MethodSpec {
        name: "fil09",
        label: "StarCraft II (Filion 2008)",
        variants: &[],
        passes: &["opaque depth", "transmittance product (depth tested)"],
        create: |ctx, scene, o| {
            Ok(Box::new(tinted::Tinted::new(
                ctx,
                scene,
                o,
                tinted::Variant::Fil09,
            )?))
        },
    },
    MethodSpec {
        name: "cssm2-msaa",
        label: "CSSM2, 4x MSAA at half resolution",
        variants: &["--format"],
        passes: &[
            "opaque depth (4x)",
            "copy depth per sample",
            "translucent per channel (sample mask)",
        ],
        create: |ctx, scene, o| Ok(Box::new(cssm2::Cssm2::new(ctx, scene, o, true)?)),
    },
    MethodSpec {
        name: "deep",
        label: "Deep shadow map (Lokovic & Veach 2000): exact",
        variants: &["--deep-budget"],
        passes: &["opaque depth", "translucent fragments into per-texel lists"],
        create: |ctx, scene, o| Ok(Box::new(deep::Deep::new(ctx, scene, o)?)),
    },
];

/// The names `--algo` accepts.
pub fn names() -> Vec<&'static str> {
    METHODS.iter().map(|m| m.name).collect()
}

pub fn spec(name: &str) -> Result<&'static MethodSpec> {
    METHODS.iter().find(|m| m.name == name).ok_or_else(|| {
        anyhow::anyhow!("unknown method {name:?}; available: {}", names().join(", "))
    })
}

pub fn create(
    algo: &str,
    ctx: &GpuContext,
    scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Box<dyn ShadowMethod>> {
    let spec = spec(algo)?;
    check_map_size(ctx, algo, options.shadow_map_size)?;
    if options.plan && !scene.has_translucent() && algo != "wil78" {
        let wil78 = self::spec("wil78")?;
        return Ok(Box::new(Planned {
            name: spec.name,
            inner: (wil78.create)(ctx, scene, options)?,
            plan: Plan {
                enabled: true,
                summary: format!(
                    "{}: no translucent casters: the Williams path (one depth pass, 9-tap hardware PCF); casters outside the light's frustum culled",
                    spec.name
                ),
            },
        }));
    }
    (spec.create)(ctx, scene, options)
}

fn check_map_size(ctx: &GpuContext, algo: &str, size: u32) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    if size == 0 || size > max {
        bail!("{algo}: shadow map size {size} is outside 1..={max} (this device's max_texture_dimension_2d)");
    }
    Ok(())
}

pub fn mirrors() -> Vec<Mirror> {
    let mut out = crate::casters::mirrors();
    out.extend(cssm1::mirrors());
    out.extend(cssm2::mirrors());
    out
}

/// Grey picture of a depth map (nearer = darker, 1.0 = white), optionally multiplied by a colour
/// map of the same size (Gos04 / Fil09).
pub fn depth_picture(depths: &[f32], tint: Option<&[[f32; 4]]>) -> Vec<u8> {
    let texels: Vec<[f32; 4]> = depths.iter().map(|&d| [d, d, d, 1.0]).collect();
    let mut rgba = crate::image_io::depth_map_picture(&texels);
    if let Some(tint) = tint {
        for (px, t) in rgba.chunks_exact_mut(4).zip(tint) {
            for c in 0..3 {
                px[c] = (px[c] as f32 * crate::image_io::linear_to_srgb(t[c])) as u8;
            }
        }
    }
    rgba
}

/// A `size` x `size` texture with `layers` layers and `samples` samples.
pub fn shadow_texture(
    ctx: &GpuContext,
    label: &str,
    size: u32,
    layers: u32,
    samples: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> Result<wgpu::Texture> {
    ctx.checked(label, || {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    })
}

/// Bilinear, clamp to edge: the colour maps of Gos04 / Fil09.
pub fn linear_sampler(ctx: &GpuContext) -> wgpu::Sampler {
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shadow colour"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

/// A depth map filtered by the 9-tap PCF (wgsl/pcf9_lookup.wgsl), one layer or one per
/// wavelength, with its comparison sampler: the shadow data of Williams 78 and End10, the depth
/// part of Gos04 / Fil09, and CSSM1's layers.
pub struct PcfDepthMap {
    pub size: u32,
    texture: wgpu::Texture,
    /// Render-target view of each layer.
    pub layers: Vec<wgpu::TextureView>,
    /// What the lookup binds: a 2-D view for one layer, a 2-D array otherwise.
    pub sampled: wgpu::TextureView,
    pub dimension: wgpu::TextureViewDimension,
    pub sampler: wgpu::Sampler,
}

impl PcfDepthMap {
    pub fn new(ctx: &GpuContext, label: &str, size: u32, layers: u32) -> Result<Self> {
        use wgpu::TextureUsages as U;
        let texture = shadow_texture(
            ctx,
            label,
            size,
            layers,
            1,
            SHADOW_DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
        )?;
        let layer_views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let dimension = if layers == 1 {
            wgpu::TextureViewDimension::D2
        } else {
            wgpu::TextureViewDimension::D2Array
        };
        let sampled = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(dimension),
            ..Default::default()
        });
        // Compare Less: lit where the receiver is nearer than the stored depth; bilinear PCF.
        let sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::Less),
            ..Default::default()
        });
        Ok(Self {
            size,
            texture,
            layers: layer_views,
            sampled,
            dimension,
            sampler,
        })
    }

    /// The (layout type, resource) pairs of the map and its comparison sampler, as the
    /// visibility modules bind them first.
    pub fn visibility_entries(&self) -> Vec<(wgpu::BindingType, wgpu::BindingResource<'_>)> {
        vec![
            (
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: self.dimension,
                    multisampled: false,
                },
                wgpu::BindingResource::TextureView(&self.sampled),
            ),
            (
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                wgpu::BindingResource::Sampler(&self.sampler),
            ),
        ]
    }

    /// Reads one layer back as f32 depths.
    pub fn read(&self, ctx: &GpuContext, layer: u32) -> Result<Vec<f32>> {
        let bytes =
            ctx.read_texture_layer(&self.texture, layer, wgpu::TextureAspect::DepthOnly, 4)?;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes).to_vec())
    }
}

/// A uniform binding's layout type.
pub fn uniform_type() -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

/// Creates a uniform buffer (for a visibility group's parameters).
pub fn params_buffer(ctx: &GpuContext, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    gpu_scene::uniform_buffer(ctx, label, bytes)
}
