//! CSSM2 (paper sec. 3.3): the three depth buffers of CSSM1 packed into one RGB colour target.
//! Passes: opaque depth (wgsl/shadow_depth_opaque.wgsl); a full-screen copy of that depth into all
//! colour channels (wgsl/cssm2_copy_depth.wgsl); the translucent casters min-blended over it
//! (wgsl/cssm2_translucent.wgsl) with the depth buffer attached read-only. The copy has a pass
//! of its own: sampling a depth texture while it is attached, even read-only, is refused by
//! wgpu's GL backend.
//! Passes the scene does not need are skipped: without opaque casters there is no depth pass and
//! no copy (the colour target is cleared to 1.0); without translucent casters no blending draws.

use anyhow::{bail, Result};
use glam::Mat4;

use super::{CasterPipeline, MethodOptions, ShadowMethod, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{texture_entry, GpuScene};
use crate::image_io;

/// Colour-target formats CSSM2 supports, with bytes per texel.
pub fn color_format_bytes(format: wgpu::TextureFormat) -> Option<u32> {
    match format {
        wgpu::TextureFormat::Rgba16Float => Some(8),
        wgpu::TextureFormat::Rgb10a2Unorm => Some(4),
        wgpu::TextureFormat::Rgba32Float => Some(16),
        _ => None,
    }
}

pub struct Cssm2 {
    format: wgpu::TextureFormat,
    size: u32,
    shadow_pass: ShadowPass,
    depth_view: wgpu::TextureView,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    copy_bind_group: wgpu::BindGroup,
    opaque_pipeline: wgpu::RenderPipeline,
    copy_pipeline: wgpu::RenderPipeline,
    translucent_pipeline: wgpu::RenderPipeline,
}

impl Cssm2 {
    pub fn new(ctx: &GpuContext, scene: &GpuScene, options: &MethodOptions) -> Result<Self> {
        let format = options.color_format;
        if color_format_bytes(format).is_none() {
            bail!("cssm2: colour target {format:?} is not supported; use Rgba16Float, Rgb10a2Unorm or Rgba32Float");
        }
        if format == wgpu::TextureFormat::Rgba32Float
            && !ctx.has_feature(wgpu::Features::FLOAT32_BLENDABLE)
        {
            bail!(
                "cssm2: an Rgba32Float colour target needs MIN blending on 32-bit floats (the FLOAT32_BLENDABLE feature), which {} lacks; use Rgba16Float",
                ctx.adapter_summary()
            );
        }
        let size = options.shadow_map_size;
        let max = ctx.device.limits().max_texture_dimension_2d;
        if size == 0 || size > max {
            bail!("cssm2: shadow map size {size} is outside 1..={max} (this device's max_texture_dimension_2d)");
        }
        let shadow_pass = ShadowPass::new(ctx);
        let extent = wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        };
        let (depth, color) = ctx.checked("cssm2 shadow-map textures", || {
            let depth = ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("cssm2 opaque depth"),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: SHADOW_DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let color = ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("cssm2 colour shadow map"),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            (depth, color)
        })?;
        let depth_view = depth.create_view(&Default::default());
        let color_view = color.create_view(&Default::default());

        let copy_layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("cssm2 copy depth"),
                entries: &[texture_entry(0, wgpu::ShaderStages::FRAGMENT, false)],
            });
        let copy_bind_group = ctx.checked("cssm2 copy-depth bind group", || {
            let depth_sample_view = depth.create_view(&wgpu::TextureViewDescriptor {
                aspect: wgpu::TextureAspect::DepthOnly,
                ..Default::default()
            });
            ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("cssm2 copy depth"),
                layout: &copy_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&depth_sample_view),
                }],
            })
        })?;

        let opaque_pipeline = CasterPipeline {
            label: "cssm2 opaque depth",
            module: "shadow_depth_opaque.wgsl",
            vertex_entry: "vs_shadow_depth_opaque",
            fragment: None,
            bind_group_layouts: vec![&shadow_pass.layout, &scene.draw_layout],
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            sample_count: 1,
        }
        .build(ctx)?;

        let copy_shader = ctx.shader("cssm2_copy_depth.wgsl")?;
        let copy_pipeline = ctx.checked(
            "pipeline cssm2 copy depth (wgsl/cssm2_copy_depth.wgsl)",
            || {
                let layout = ctx
                    .device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("cssm2 copy depth"),
                        bind_group_layouts: &[Some(&copy_layout)],
                        immediate_size: 0,
                    });
                ctx.device
                    .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("cssm2 copy depth"),
                        layout: Some(&layout),
                        vertex: wgpu::VertexState {
                            module: &copy_shader,
                            entry_point: Some("vs_cssm2_copy_depth"),
                            compilation_options: Default::default(),
                            buffers: &[],
                        },
                        primitive: Default::default(),
                        depth_stencil: None,
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: &copy_shader,
                            entry_point: Some("fs_cssm2_copy_depth"),
                            compilation_options: Default::default(),
                            targets: &[Some(wgpu::ColorTargetState {
                                format,
                                blend: None,
                                write_mask: wgpu::ColorWrites::ALL,
                            })],
                        }),
                        multiview_mask: None,
                        cache: None,
                    })
            },
        )?;

        let min_blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Min,
        };
        let translucent_pipeline = CasterPipeline {
            label: "cssm2 translucent",
            module: "cssm2_translucent.wgsl",
            vertex_entry: "vs_cssm2_translucent",
            fragment: Some((
                "fs_cssm2_translucent",
                vec![Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState {
                        color: min_blend,
                        alpha: min_blend,
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            )),
            bind_group_layouts: vec![
                &shadow_pass.layout,
                &scene.draw_layout,
                &scene.material_layout,
            ],
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Less,
            sample_count: 1,
        }
        .build(ctx)?;

        Ok(Self {
            format,
            size,
            shadow_pass,
            depth_view,
            color,
            color_view,
            copy_bind_group,
            opaque_pipeline,
            copy_pipeline,
            translucent_pipeline,
        })
    }

    /// One render pass into the colour target. `depth`: None for no depth attachment (the copy),
    /// Some(None) for the opaque depth attached read-only, Some(Some(ops)) for a cleared one.
    /// The colour target is cleared when this pass is the first to write it and loaded otherwise.
    fn color_pass(
        &self,
        ctx: &GpuContext,
        timer: &mut PassTimer,
        name: &str,
        depth: Option<Option<wgpu::Operations<f32>>>,
        record: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) -> Result<()> {
        let first_write = !matches!(depth, Some(None));
        let start = std::time::Instant::now();
        ctx.checked(&format!("{name} pass"), || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some(name),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &self.color_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: if first_write {
                                wgpu::LoadOp::Clear(wgpu::Color::WHITE)
                            } else {
                                wgpu::LoadOp::Load
                            },
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: depth.map(|depth_ops| {
                        wgpu::RenderPassDepthStencilAttachment {
                            view: &self.depth_view,
                            depth_ops,
                            stencil_ops: None,
                        }
                    }),
                    timestamp_writes: timer.render_writes(name),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                record(&mut pass);
            }
            ctx.queue.submit([encoder.finish()]);
        })?;
        if timer.wants_cpu_timing() {
            ctx.wait(name)?;
            timer.record_cpu(start.elapsed().as_secs_f64() * 1e3);
        }
        Ok(())
    }

    /// The CSSM2 colour target (what the lookup reads).
    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.color_view
    }
}

impl ShadowMethod for Cssm2 {
    fn name(&self) -> &'static str {
        "cssm2"
    }

    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light_from_world: Mat4,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.shadow_pass.update(ctx, light_from_world, seed);
        let has_opaque = scene.opaque().next().is_some();
        if has_opaque {
            let start = std::time::Instant::now();
            ctx.checked("cssm2 opaque depth pass", || {
                let mut encoder = ctx.device.create_command_encoder(&Default::default());
                {
                    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("cssm2 opaque depth"),
                        color_attachments: &[],
                        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                            view: &self.depth_view,
                            depth_ops: Some(wgpu::Operations {
                                load: wgpu::LoadOp::Clear(1.0),
                                store: wgpu::StoreOp::Store,
                            }),
                            stencil_ops: None,
                        }),
                        timestamp_writes: timer.render_writes("cssm2 opaque depth"),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    pass.set_pipeline(&self.opaque_pipeline);
                    pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                    scene.bind_geometry(&mut pass, 1);
                    for d in scene.opaque() {
                        scene.draw(&mut pass, d, None);
                    }
                }
                ctx.queue.submit([encoder.finish()]);
            })?;
            if timer.wants_cpu_timing() {
                ctx.wait("cssm2 opaque depth pass")?;
                timer.record_cpu(start.elapsed().as_secs_f64() * 1e3);
            }
        }
        if has_opaque {
            self.color_pass(ctx, timer, "cssm2 copy depth", None, |pass| {
                pass.set_pipeline(&self.copy_pipeline);
                pass.set_bind_group(0, &self.copy_bind_group, &[]);
                pass.draw(0..3, 0..1);
            })?;
        }
        if scene.translucent().next().is_some() || !has_opaque {
            // Without opaque casters nothing filled the depth buffer: clear it here (to 1.0, the
            // far plane) along with the colour target (1.0: no occluder in any channel).
            let depth_ops = (!has_opaque).then_some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            });
            self.color_pass(ctx, timer, "cssm2 translucent", Some(depth_ops), |pass| {
                pass.set_pipeline(&self.translucent_pipeline);
                pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                scene.bind_geometry(pass, 1);
                for d in scene.translucent() {
                    scene.draw(pass, d, Some(2));
                }
            })?;
        }
        Ok(())
    }

    fn probe_module(&self) -> (&'static str, &'static str) {
        ("harness/probe_cssm2.wgsl", "cs_probe_cssm2")
    }

    fn lit_module(&self) -> &'static str {
        "harness/lit_receiver.wgsl"
    }

    fn lookup_layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry> {
        // Unfilterable: the lookup only uses textureLoad, so Rgba32Float needs no FLOAT32_FILTERABLE.
        vec![texture_entry(first, visibility, false)]
    }

    fn lookup_entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>> {
        vec![wgpu::BindGroupEntry {
            binding: first,
            resource: wgpu::BindingResource::TextureView(&self.color_view),
        }]
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        let bytes = ctx.read_texture(&self.color, color_format_bytes(self.format).unwrap())?;
        let texels = image_io::decode_rgba(self.format, &bytes)?;
        Ok((self.size, self.size, image_io::depth_map_picture(&texels)))
    }

    fn describe(&self) -> String {
        format!(
            "cssm2: {}x{} {:?} colour target ({} bytes/texel) + {:?} depth (transient)",
            self.size,
            self.size,
            self.format,
            color_format_bytes(self.format).unwrap(),
            SHADOW_DEPTH_FORMAT
        )
    }
}
