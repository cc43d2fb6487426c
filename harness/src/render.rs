//! `cssm render`: the camera view lit by one shadow-casting light through a method's visibility
//! module (harness/wgsl/lit_surface.wgsl composed with the method's visibility_*.wgsl), the
//! shadow-map picture and the pass timings.

use anyhow::Result;
use wgpu::util::DeviceExt as _;

use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{self, GpuScene};
use crate::image_io;
use crate::methods::ShadowMethod;
use crate::receivers::ReceiverView;
use crate::scene::Scene;

const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const CAMERA_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What one render produced.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// sRGB RGBA8, top row first.
    pub image: Vec<u8>,
    /// (pass name, milliseconds), shadow passes first.
    pub timings: Vec<(String, f64)>,
    /// Whether the timings come from GPU timestamp queries (else the CPU clock).
    pub gpu_timestamps: bool,
}

/// The camera pipelines of one method: lit_surface.wgsl composed with its visibility module.
pub struct LitPipelines {
    view_layout: wgpu::BindGroupLayout,
    opaque: wgpu::RenderPipeline,
    transmit: wgpu::RenderPipeline,
    reflect_add: wgpu::RenderPipeline,
}

impl LitPipelines {
    pub fn new(ctx: &GpuContext, gpu_scene: &GpuScene, method: &dyn ShadowMethod) -> Result<Self> {
        let visibility = method.visibility();
        let shader = ctx.shader(&[visibility.module, "harness/lit_surface.wgsl"])?;
        let entries = [gpu_scene::uniform_layout_entry(
            0,
            wgpu::ShaderStages::VERTEX_FRAGMENT,
        )];
        ctx.checked(
            &format!(
                "camera pipelines ({}+harness/wgsl/lit_surface.wgsl)",
                visibility.module
            ),
            || {
                let view_layout =
                    ctx.device
                        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                            label: Some("ReceiverView"),
                            entries: &entries,
                        });
                let layout = ctx
                    .device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("camera"),
                        bind_group_layouts: &[
                            Some(&view_layout),
                            Some(&gpu_scene.draw_layout),
                            Some(&gpu_scene.material_layout),
                            Some(&visibility.layout),
                        ],
                        immediate_size: 0,
                    });
                let make = |label: &str,
                            entry: &str,
                            blend: Option<wgpu::BlendState>,
                            depth_write: bool| {
                    ctx.device
                        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                            label: Some(label),
                            layout: Some(&layout),
                            vertex: wgpu::VertexState {
                                module: &shader,
                                entry_point: Some("vs_lit"),
                                compilation_options: Default::default(),
                                buffers: &[Some(gpu_scene::vertex_layout())],
                            },
                            primitive: Default::default(),
                            depth_stencil: Some(wgpu::DepthStencilState {
                                format: CAMERA_DEPTH_FORMAT,
                                depth_write_enabled: Some(depth_write),
                                depth_compare: Some(wgpu::CompareFunction::Less),
                                stencil: Default::default(),
                                bias: Default::default(),
                            }),
                            multisample: Default::default(),
                            fragment: Some(wgpu::FragmentState {
                                module: &shader,
                                entry_point: Some(entry),
                                compilation_options: Default::default(),
                                targets: &[Some(wgpu::ColorTargetState {
                                    format: HDR_FORMAT,
                                    blend,
                                    write_mask: wgpu::ColorWrites::ALL,
                                })],
                            }),
                            multiview_mask: None,
                            cache: None,
                        })
                };
                let multiply = wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Zero,
                    dst_factor: wgpu::BlendFactor::Src,
                    operation: wgpu::BlendOperation::Add,
                };
                let add = wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::One,
                    dst_factor: wgpu::BlendFactor::One,
                    operation: wgpu::BlendOperation::Add,
                };
                let keep_alpha = wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Zero,
                    dst_factor: wgpu::BlendFactor::One,
                    operation: wgpu::BlendOperation::Add,
                };
                Self {
                    opaque: make("camera opaque", "fs_lit_reflect", None, true),
                    transmit: make(
                        "camera transmit",
                        "fs_lit_transmit",
                        Some(wgpu::BlendState {
                            color: multiply,
                            alpha: keep_alpha,
                        }),
                        false,
                    ),
                    reflect_add: make(
                        "camera reflect",
                        "fs_lit_reflect",
                        Some(wgpu::BlendState {
                            color: add,
                            alpha: keep_alpha,
                        }),
                        false,
                    ),
                    view_layout,
                }
            },
        )
    }
}

/// Generates the method's shadow data and renders the lit camera view (one frame: builds the
/// camera pipelines too; frame loops build `LitPipelines` once and call `render_with`).
pub fn render(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
) -> Result<RenderOutput> {
    render_with(
        ctx,
        scene,
        gpu_scene,
        method,
        &LitPipelines::new(ctx, gpu_scene, method)?,
    )
}

/// `render` with camera pipelines built by the caller for this method and scene upload.
pub fn render_with(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &LitPipelines,
) -> Result<RenderOutput> {
    let mut timer = PassTimer::new(ctx, 24);
    method.generate(
        ctx,
        gpu_scene,
        &scene.shadow_light(),
        scene.seed,
        &mut timer,
    )?;

    let (width, height) = scene.image_size;
    let max = ctx.device.limits().max_texture_dimension_2d;
    if width > max || height > max {
        anyhow::bail!(
            "image {width}x{height} exceeds this device's max_texture_dimension_2d {max}"
        );
    }
    let uniforms = ReceiverView::new(scene);
    let start = std::time::Instant::now();
    let target = ctx.checked("camera pass", || {
        let view_buffer = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("ReceiverView"),
                contents: bytemuck::bytes_of(&uniforms),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let view_group = gpu_scene::bind_group(
            &ctx.device,
            "ReceiverView",
            &pipelines.view_layout,
            &[view_buffer.as_entire_binding()],
        );
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let target = texture(
            "camera HDR",
            HDR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
            "camera depth",
            CAMERA_DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let target_view = target.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());

        // Translucent surfaces far to near (appendix: strict depth order for transmission).
        let eye = scene.camera.position;
        let mut translucent: Vec<_> = gpu_scene.translucent().collect();
        translucent.sort_by(|a, b| {
            (b.centroid - eye)
                .length()
                .total_cmp(&(a.centroid - eye).length())
        });

        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("camera"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.02,
                            g: 0.02,
                            b: 0.025,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: timer.render_writes("camera (lit)"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &view_group, &[]);
            pass.set_bind_group(3, &method.visibility().group, &[]);
            gpu_scene.bind_geometry(&mut pass, 1);
            pass.set_pipeline(&pipelines.opaque);
            for d in gpu_scene.opaque() {
                gpu_scene.draw(&mut pass, d, Some(2));
            }
            for d in translucent {
                pass.set_pipeline(&pipelines.transmit);
                gpu_scene.draw(&mut pass, d, Some(2));
                pass.set_pipeline(&pipelines.reflect_add);
                gpu_scene.draw(&mut pass, d, Some(2));
            }
        }
        ctx.queue.submit([encoder.finish()]);
        target
    })?;
    if timer.wants_cpu_timing() {
        ctx.wait("camera pass")?;
        timer.record_cpu(start.elapsed().as_secs_f64() * 1e3);
    }
    let timings = timer.finish(ctx)?;
    let bytes = ctx.read_texture(&target, 8)?;
    let texels = image_io::decode_rgba(HDR_FORMAT, &bytes)?;
    let mut image = Vec::with_capacity(texels.len() * 4);
    for t in texels {
        image.extend_from_slice(&image_io::to_srgb8([t[0], t[1], t[2]]));
        image.push(255);
    }
    Ok(RenderOutput {
        width,
        height,
        image,
        timings,
        gpu_timestamps: !timer.wants_cpu_timing(),
    })
}
