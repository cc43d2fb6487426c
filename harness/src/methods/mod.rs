//! Shadow methods. Each renders its shadow data from the shared `GpuScene` and exposes the
//! resources its kit lookup reads, so the probe and the camera pass plug any method in the same
//! way. The shared pieces (light uniforms, caster pipelines) live here, once.

pub mod cssm1;
pub mod cssm2;
pub mod pcf_depth;
pub mod tinted;

use anyhow::{bail, Result};
use glam::Mat4;
use wgpu::util::DeviceExt as _;

use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{self, GpuScene};

/// `ShadowPassUniforms` of shadow_caster.wgsl (80 bytes with WGSL's padding).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadowPassUniforms {
    pub light_from_world: [[f32; 4]; 4],
    pub seed: u32,
    pub _pad: [u32; 3],
}

/// Group 0 of every caster pass: the light's transform and the seed.
pub struct ShadowPass {
    pub layout: wgpu::BindGroupLayout,
    pub buffer: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

impl ShadowPass {
    pub fn new(ctx: &GpuContext) -> Self {
        let layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("ShadowPassUniforms"),
                entries: &[gpu_scene::uniform_layout_entry(
                    0,
                    wgpu::ShaderStages::VERTEX_FRAGMENT,
                )],
            });
        let buffer = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("ShadowPassUniforms"),
                contents: bytemuck::bytes_of(&ShadowPassUniforms {
                    light_from_world: Mat4::IDENTITY.to_cols_array_2d(),
                    seed: 0,
                    _pad: [0; 3],
                }),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ShadowPassUniforms"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        Self {
            layout,
            buffer,
            bind_group,
        }
    }

    pub fn update(&self, ctx: &GpuContext, light_from_world: Mat4, seed: u32) {
        ctx.queue.write_buffer(
            &self.buffer,
            0,
            bytemuck::bytes_of(&ShadowPassUniforms {
                light_from_world: light_from_world.to_cols_array_2d(),
                seed,
                _pad: [0; 3],
            }),
        );
    }
}

/// The light-space depth format of every method's depth pass.
pub const SHADOW_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A caster pipeline (vertex stream of shadow_caster.wgsl, cull none) of kit module `module`.
pub struct CasterPipeline<'a> {
    pub label: &'a str,
    pub module: &'a str,
    pub vertex_entry: &'a str,
    /// (entry point, colour targets); None for depth-only passes.
    pub fragment: Option<(&'a str, Vec<Option<wgpu::ColorTargetState>>)>,
    pub bind_group_layouts: Vec<&'a wgpu::BindGroupLayout>,
    /// (depth write, compare) against a SHADOW_DEPTH_FORMAT attachment; None for no depth.
    pub depth: Option<(bool, wgpu::CompareFunction)>,
    pub sample_count: u32,
}

impl CasterPipeline<'_> {
    pub fn build(self, ctx: &GpuContext) -> Result<wgpu::RenderPipeline> {
        let shader = ctx.shader(self.module)?;
        let layouts: Vec<Option<&wgpu::BindGroupLayout>> =
            self.bind_group_layouts.iter().copied().map(Some).collect();
        ctx.checked(
            &format!("pipeline {} (wgsl/{})", self.label, self.module),
            || {
                let layout = ctx
                    .device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(self.label),
                        bind_group_layouts: &layouts,
                        immediate_size: 0,
                    });
                let targets;
                let fragment = match &self.fragment {
                    Some((entry, t)) => {
                        targets = t.clone();
                        Some(wgpu::FragmentState {
                            module: &shader,
                            entry_point: Some(entry),
                            compilation_options: Default::default(),
                            targets: &targets,
                        })
                    }
                    None => None,
                };
                ctx.device
                    .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(self.label),
                        layout: Some(&layout),
                        vertex: wgpu::VertexState {
                            module: &shader,
                            entry_point: Some(self.vertex_entry),
                            compilation_options: Default::default(),
                            buffers: &[Some(gpu_scene::vertex_layout())],
                        },
                        primitive: wgpu::PrimitiveState {
                            cull_mode: None,
                            ..Default::default()
                        },
                        depth_stencil: self.depth.map(|(write, compare)| wgpu::DepthStencilState {
                            format: SHADOW_DEPTH_FORMAT,
                            depth_write_enabled: Some(write),
                            depth_compare: Some(compare),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: wgpu::MultisampleState {
                            count: self.sample_count,
                            ..Default::default()
                        },
                        fragment,
                        multiview_mask: None,
                        cache: None,
                    })
            },
        )
    }
}

/// What a method hands to the lookup passes (probe, camera): its kit files and its resources,
/// bound after the pass's own bindings.
pub trait ShadowMethod {
    /// The `--algo` name.
    fn name(&self) -> &'static str;
    /// Renders the shadow data for this light and seed. Passes are timed into `timer`.
    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light_from_world: Mat4,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()>;
    /// Kit pass module and entry point of the probe compute shader.
    fn probe_module(&self) -> (&'static str, &'static str);
    /// Kit pass module of the camera pass (entry points vs_lit, fs_lit_reflect, fs_lit_transmit).
    fn lit_module(&self) -> &'static str;
    /// Layout entries of the lookup's resources, numbered from `first`.
    fn lookup_layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry>;
    /// The matching bind group entries.
    fn lookup_entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>>;
    /// The shadow map as an image (Figure 2, right) of `width` x `height` RGBA8 sRGB.
    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)>;
    /// One line about the resources, for reports (format, size, bytes per texel).
    fn describe(&self) -> String;
    /// Method parameters the lookup reads from the pass uniforms (`shadow_params` of
    /// harness/lit_common.wgsl, `wavelengths` of harness/probe_common.wgsl): x = CSSM1's
    /// wavelength count.
    fn shadow_params(&self) -> [u32; 4] {
        [0; 4]
    }
}

/// `StochasticCaster` of wgsl/stochastic_depth.wgsl (16 bytes).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StochasticCaster {
    pub transmission: f32,
    pub alpha: f32,
    pub wavelength: u32,
    pub _pad: u32,
}

/// The discard-based stochastic depth pipeline (wgsl/stochastic_depth.wgsl) of CSSM1 and End10.
pub fn stochastic_depth_pipeline(
    ctx: &GpuContext,
    shadow_pass: &ShadowPass,
    scene: &GpuScene,
) -> Result<wgpu::RenderPipeline> {
    CasterPipeline {
        label: "stochastic depth",
        module: "stochastic_depth.wgsl",
        vertex_entry: "vs_stochastic_depth",
        fragment: Some(("fs_stochastic_depth", vec![])),
        bind_group_layouts: vec![
            &shadow_pass.layout,
            &scene.draw_layout,
            &scene.material_layout,
        ],
        depth: Some((true, wgpu::CompareFunction::Less)),
        sample_count: 1,
    }
    .build(ctx)
}

/// Draws the translucent casters with the stochastic depth pipeline, binding each material's
/// group from `groups` (indexed by material).
pub fn draw_stochastic(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    shadow_pass: &ShadowPass,
    scene: &GpuScene,
    groups: &[wgpu::BindGroup],
) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, &shadow_pass.bind_group, &[]);
    scene.bind_geometry(pass, 1);
    for d in scene.translucent() {
        pass.set_bind_group(2, &groups[d.material], &[]);
        scene.draw(pass, d, None);
    }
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

/// The methods `--algo` accepts.
pub const ALGOS: &[&str] = &[
    "cssm2",
    "cssm2-msaa",
    "cssm1",
    "wil78",
    "end10",
    "gos04",
    "fil09",
];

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
}

impl Default for MethodOptions {
    fn default() -> Self {
        Self {
            shadow_map_size: 1024,
            color_format: wgpu::TextureFormat::Rgba16Float,
            wavelengths: 3,
            wil78_ignore_translucent: false,
        }
    }
}

pub fn create(
    algo: &str,
    ctx: &GpuContext,
    scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Box<dyn ShadowMethod>> {
    check_map_size(ctx, algo, options.shadow_map_size)?;
    Ok(match algo {
        "cssm2" => Box::new(cssm2::Cssm2::new(ctx, scene, options, false)?),
        "cssm2-msaa" => Box::new(cssm2::Cssm2::new(ctx, scene, options, true)?),
        "cssm1" => Box::new(cssm1::Cssm1::new(ctx, scene, options)?),
        "wil78" => Box::new(pcf_depth::PcfDepth::new(
            ctx,
            scene,
            options,
            pcf_depth::Variant::Wil78,
        )?),
        "end10" => Box::new(pcf_depth::PcfDepth::new(
            ctx,
            scene,
            options,
            pcf_depth::Variant::End10,
        )?),
        "gos04" => Box::new(tinted::Tinted::new(
            ctx,
            scene,
            options,
            tinted::Variant::Gos04,
        )?),
        "fil09" => Box::new(tinted::Tinted::new(
            ctx,
            scene,
            options,
            tinted::Variant::Fil09,
        )?),
        other => bail!("unknown --algo {other:?}; available: {}", ALGOS.join(", ")),
    })
}

fn check_map_size(ctx: &GpuContext, algo: &str, size: u32) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    if size == 0 || size > max {
        bail!("{algo}: shadow map size {size} is outside 1..={max} (this device's max_texture_dimension_2d)");
    }
    Ok(())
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

pub fn depth_texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

pub fn sampler_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::SamplerBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Sampler(ty),
        count: None,
    }
}

/// The depth-only pipeline of opaque casters (wgsl/shadow_depth_opaque.wgsl), shared by every
/// method's depth pass.
pub fn opaque_depth_pipeline(
    ctx: &GpuContext,
    shadow_pass: &ShadowPass,
    scene: &GpuScene,
    samples: u32,
) -> Result<wgpu::RenderPipeline> {
    CasterPipeline {
        label: "opaque depth",
        module: "shadow_depth_opaque.wgsl",
        vertex_entry: "vs_shadow_depth_opaque",
        fragment: None,
        bind_group_layouts: vec![&shadow_pass.layout, &scene.draw_layout],
        depth: Some((true, wgpu::CompareFunction::Less)),
        sample_count: samples,
    }
    .build(ctx)
}

/// A depth-only render pass cleared to 1.0.
pub fn begin_depth_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow depth"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime()
}

/// Draws `draws` with the opaque depth pipeline on `pass`.
pub fn draw_opaque<'a>(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    shadow_pass: &ShadowPass,
    scene: &GpuScene,
    draws: impl Iterator<Item = &'a gpu_scene::Draw>,
) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, &shadow_pass.bind_group, &[]);
    scene.bind_geometry(pass, 1);
    for d in draws {
        scene.draw(pass, d, None);
    }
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
    sampled: wgpu::TextureView,
    dimension: wgpu::TextureViewDimension,
    sampler: wgpu::Sampler,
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

    /// Layout entries of the map and its comparison sampler, from binding `first`.
    pub fn layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry> {
        vec![
            depth_texture_entry(first, visibility, self.dimension),
            sampler_entry(first + 1, visibility, wgpu::SamplerBindingType::Comparison),
        ]
    }

    /// The matching bind group entries.
    pub fn entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>> {
        vec![
            wgpu::BindGroupEntry {
                binding: first,
                resource: wgpu::BindingResource::TextureView(&self.sampled),
            },
            wgpu::BindGroupEntry {
                binding: first + 1,
                resource: wgpu::BindingResource::Sampler(&self.sampler),
            },
        ]
    }

    /// Reads one layer back as f32 depths.
    pub fn read(&self, ctx: &GpuContext, layer: u32) -> Result<Vec<f32>> {
        let bytes =
            ctx.read_texture_layer(&self.texture, layer, wgpu::TextureAspect::DepthOnly, 4)?;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes).to_vec())
    }
}
