//! Shadow methods. Each renders its shadow data from the shared `GpuScene` and exposes the
//! resources its kit lookup reads, so the probe and the camera pass plug any method in the same
//! way. The shared pieces (light uniforms, caster pipelines) live here, once.

pub mod cssm2;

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
    pub depth_write: bool,
    pub depth_compare: wgpu::CompareFunction,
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
                        depth_stencil: Some(wgpu::DepthStencilState {
                            format: SHADOW_DEPTH_FORMAT,
                            depth_write_enabled: Some(self.depth_write),
                            depth_compare: Some(self.depth_compare),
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
}

/// The methods `--algo` accepts.
pub const ALGOS: &[&str] = &["cssm2"];

/// Options that select a method's variant.
#[derive(Clone, Debug)]
pub struct MethodOptions {
    pub shadow_map_size: u32,
    pub color_format: wgpu::TextureFormat,
}

impl Default for MethodOptions {
    fn default() -> Self {
        Self {
            shadow_map_size: 1024,
            color_format: wgpu::TextureFormat::Rgba16Float,
        }
    }
}

pub fn create(
    algo: &str,
    ctx: &GpuContext,
    scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Box<dyn ShadowMethod>> {
    match algo {
        "cssm2" => Ok(Box::new(cssm2::Cssm2::new(ctx, scene, options)?)),
        other => bail!("unknown --algo {other:?}; available: {}", ALGOS.join(", ")),
    }
}
