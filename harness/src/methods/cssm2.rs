//! CSSM2 (paper sec. 3.3): the three depth buffers of CSSM1 packed into one RGB colour target.
//! Passes: opaque depth (wgsl/shadow_depth_opaque.wgsl); a full-screen copy of that depth into all
//! colour channels (wgsl/cssm2_copy_depth.wgsl); the translucent casters min-blended over it
//! (wgsl/cssm2_translucent.wgsl) with the depth buffer attached read-only. The copy has a pass
//! of its own: sampling a depth texture while it is attached, even read-only, is refused by
//! wgpu's GL backend. Passes the scene does not need are skipped: without opaque casters there
//! is no depth pass and no copy (the translucent pass clears the colour target to 1.0); without
//! translucent casters no blending pass.

use anyhow::{bail, Result};
use glam::Mat4;

use super::{
    begin_depth_pass, draw_opaque, opaque_depth_pipeline, shadow_texture, CasterPipeline,
    MethodOptions, ShadowMethod, ShadowPass, SHADOW_DEPTH_FORMAT,
};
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

/// Refuses colour targets CSSM2 cannot min-blend on this device.
pub fn check_color_format(ctx: &GpuContext, format: wgpu::TextureFormat) -> Result<()> {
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
    Ok(())
}

/// The MIN blend of every CSSM2 translucent pass (paper: glBlendEquation(MIN), glBlendFunc(ONE, ONE)).
pub fn min_blend() -> wgpu::BlendState {
    let min = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Min,
    };
    wgpu::BlendState {
        color: min,
        alpha: min,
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
        check_color_format(ctx, format)?;
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::new(ctx);
        use wgpu::TextureUsages as U;
        let depth = shadow_texture(
            ctx,
            "cssm2 opaque depth",
            size,
            1,
            1,
            SHADOW_DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        )?;
        let color = shadow_texture(
            ctx,
            "cssm2 colour shadow map",
            size,
            1,
            1,
            format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
        )?;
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
        let opaque_pipeline = opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?;
        let copy_pipeline =
            copy_depth_pipeline(ctx, "cssm2_copy_depth.wgsl", &copy_layout, format, 1)?;
        let translucent_pipeline = CasterPipeline {
            label: "cssm2 translucent",
            module: "cssm2_translucent.wgsl",
            vertex_entry: "vs_cssm2_translucent",
            fragment: Some((
                "fs_cssm2_translucent",
                vec![Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(min_blend()),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            )),
            bind_group_layouts: vec![
                &shadow_pass.layout,
                &scene.draw_layout,
                &scene.material_layout,
            ],
            depth: Some((false, wgpu::CompareFunction::Less)),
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
}

/// The full-screen depth-to-colour copy pipeline of kit module `module` (entry points
/// vs_<stem>, fs_<stem>), shared by CSSM2 and CSSM2-MSAA.
pub fn copy_depth_pipeline(
    ctx: &GpuContext,
    module: &str,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
    samples: u32,
) -> Result<wgpu::RenderPipeline> {
    let shader = ctx.shader(module)?;
    let stem = module.trim_end_matches(".wgsl");
    let (vs, fs) = (format!("vs_{stem}"), format!("fs_{stem}"));
    ctx.checked(&format!("pipeline {stem} (wgsl/{module})"), || {
        let pipeline_layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(stem),
                bind_group_layouts: &[Some(layout)],
                immediate_size: 0,
            });
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(stem),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(&vs),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(&fs),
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
    })
}

/// A render pass into a CSSM2 colour target. `depth`: None for no depth attachment (the copy),
/// Some(None) for the opaque depth attached read-only, Some(Some(ops)) for a cleared one. The
/// colour target is cleared to 1.0 when this pass is the first to write it, loaded otherwise.
pub fn begin_color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color_view: &wgpu::TextureView,
    depth_view: &wgpu::TextureView,
    depth: Option<Option<wgpu::Operations<f32>>>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let first_write = !matches!(depth, Some(None));
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("cssm2 colour"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color_view,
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
                    view: depth_view,
                    depth_ops,
                    stencil_ops: None,
                }
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime()
}

/// Depth ops of the translucent pass: read-only over the opaque pass's depth, or a cleared
/// buffer (to 1.0, the far plane) when the scene has no opaque casters.
pub fn translucent_depth_ops(has_opaque: bool) -> Option<Option<wgpu::Operations<f32>>> {
    Some((!has_opaque).then_some(wgpu::Operations {
        load: wgpu::LoadOp::Clear(1.0),
        store: wgpu::StoreOp::Discard,
    }))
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
            ctx.timed_pass(timer, "cssm2 opaque depth", |encoder, ts| {
                let mut pass = begin_depth_pass(encoder, &self.depth_view, ts);
                draw_opaque(
                    &mut pass,
                    &self.opaque_pipeline,
                    &self.shadow_pass,
                    scene,
                    scene.opaque(),
                );
            })?;
            ctx.timed_pass(timer, "cssm2 copy depth", |encoder, ts| {
                let mut pass =
                    begin_color_pass(encoder, &self.color_view, &self.depth_view, None, ts);
                pass.set_pipeline(&self.copy_pipeline);
                pass.set_bind_group(0, &self.copy_bind_group, &[]);
                pass.draw(0..3, 0..1);
            })?;
        }
        if scene.translucent().next().is_some() || !has_opaque {
            ctx.timed_pass(timer, "cssm2 translucent", |encoder, ts| {
                let mut pass = begin_color_pass(
                    encoder,
                    &self.color_view,
                    &self.depth_view,
                    translucent_depth_ops(has_opaque),
                    ts,
                );
                pass.set_pipeline(&self.translucent_pipeline);
                pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                scene.bind_geometry(&mut pass, 1);
                for d in scene.translucent() {
                    scene.draw(&mut pass, d, Some(2));
                }
            })?;
        }
        Ok(())
    }

    fn probe_module(&self) -> (&'static str, &'static str) {
        ("harness/probe_cssm2.wgsl", "cs_probe")
    }

    fn lit_module(&self) -> &'static str {
        "harness/lit_cssm2.wgsl"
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
