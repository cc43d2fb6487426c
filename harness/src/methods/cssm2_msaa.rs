//! CSSM2-MSAA (paper sec. 3.5): CSSM2 rendered at half resolution per axis with 4 samples per
//! pixel, so the map holds as many stochastic decisions as the full-resolution one at a quarter
//! of the fragments. The translucent decision is made per sample by writing the coverage mask
//! (wgsl/cssm2_translucent_msaa.wgsl); since one mask serves all channels and CSSM2 decides each
//! channel on its own, the translucent casters are drawn once per channel with that channel's
//! write mask. The lookup (wgsl/cssm2_msaa_lookup.wgsl) places the 13 taps in full-resolution
//! texels and reads, for each, the sample in its quadrant of the low-resolution pixel.

use anyhow::Result;
use glam::Mat4;
use wgpu::util::DeviceExt as _;

use super::cssm2::{
    begin_color_pass, check_color_format, color_format_bytes, copy_depth_pipeline, min_blend,
    translucent_depth_ops,
};
use super::{
    begin_depth_pass, draw_opaque, opaque_depth_pipeline, shadow_texture, CasterPipeline,
    MethodOptions, ShadowMethod, ShadowPass, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{uniform_layout_entry, GpuScene};
use crate::image_io;

/// Samples per pixel (4x is what lavapipe, and every WebGPU device, supports).
pub const SAMPLES: u32 = 4;

fn multisampled_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: true,
        },
        count: None,
    }
}

pub struct Cssm2Msaa {
    format: wgpu::TextureFormat,
    /// Pixels per side of the multisampled map (half the equivalent resolution).
    pixels: u32,
    shadow_pass: ShadowPass,
    depth_view: wgpu::TextureView,
    color_view: wgpu::TextureView,
    copy_bind_group: wgpu::BindGroup,
    channel_groups: Vec<wgpu::BindGroup>,
    opaque_pipeline: wgpu::RenderPipeline,
    copy_pipeline: wgpu::RenderPipeline,
    /// One per channel (write mask R, G, B).
    translucent_pipelines: Vec<wgpu::RenderPipeline>,
}

impl Cssm2Msaa {
    pub fn new(ctx: &GpuContext, scene: &GpuScene, options: &MethodOptions) -> Result<Self> {
        let format = options.color_format;
        check_color_format(ctx, format)?;
        let pixels = options.shadow_map_size.div_ceil(2);
        let shadow_pass = ShadowPass::new(ctx);
        use wgpu::TextureUsages as U;
        let depth = shadow_texture(
            ctx,
            "cssm2-msaa opaque depth",
            pixels,
            1,
            SAMPLES,
            SHADOW_DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        )?;
        let color = shadow_texture(
            ctx,
            "cssm2-msaa colour shadow map",
            pixels,
            1,
            SAMPLES,
            format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        )?;
        let copy_layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("cssm2-msaa copy depth"),
                entries: &[multisampled_entry(0, wgpu::ShaderStages::FRAGMENT)],
            });
        let copy_bind_group = ctx.checked("cssm2-msaa copy-depth bind group", || {
            let view = depth.create_view(&wgpu::TextureViewDescriptor {
                aspect: wgpu::TextureAspect::DepthOnly,
                ..Default::default()
            });
            ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("cssm2-msaa copy depth"),
                layout: &copy_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            })
        })?;
        let channel_layout =
            ctx.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("Cssm2MsaaChannel"),
                    entries: &[uniform_layout_entry(0, wgpu::ShaderStages::FRAGMENT)],
                });
        let channel_groups = (0..3u32)
            .map(|c| {
                let buffer = ctx
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("Cssm2MsaaChannel"),
                        contents: bytemuck::cast_slice(&[c, SAMPLES, 0, 0]),
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("Cssm2MsaaChannel"),
                    layout: &channel_layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: buffer.as_entire_binding(),
                    }],
                })
            })
            .collect();
        let translucent_pipelines = [
            wgpu::ColorWrites::RED,
            wgpu::ColorWrites::GREEN,
            wgpu::ColorWrites::BLUE,
        ]
        .into_iter()
        .map(|write_mask| {
            CasterPipeline {
                label: "cssm2-msaa translucent",
                module: "cssm2_translucent_msaa.wgsl",
                vertex_entry: "vs_cssm2_translucent_msaa",
                fragment: Some((
                    "fs_cssm2_translucent_msaa",
                    vec![Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(min_blend()),
                        write_mask,
                    })],
                )),
                bind_group_layouts: vec![
                    &shadow_pass.layout,
                    &scene.draw_layout,
                    &scene.material_layout,
                    &channel_layout,
                ],
                depth: Some((false, wgpu::CompareFunction::Less)),
                sample_count: SAMPLES,
            }
            .build(ctx)
        })
        .collect::<Result<_>>()?;
        Ok(Self {
            format,
            pixels,
            opaque_pipeline: opaque_depth_pipeline(ctx, &shadow_pass, scene, SAMPLES)?,
            copy_pipeline: copy_depth_pipeline(
                ctx,
                "cssm2_copy_depth_msaa.wgsl",
                &copy_layout,
                format,
                SAMPLES,
            )?,
            shadow_pass,
            depth_view: depth.create_view(&Default::default()),
            color_view: color.create_view(&Default::default()),
            copy_bind_group,
            channel_groups,
            translucent_pipelines,
        })
    }
}

impl ShadowMethod for Cssm2Msaa {
    fn name(&self) -> &'static str {
        "cssm2-msaa"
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
            ctx.timed_pass(timer, "cssm2-msaa opaque depth", |encoder, ts| {
                let mut pass = begin_depth_pass(encoder, &self.depth_view, ts);
                draw_opaque(
                    &mut pass,
                    &self.opaque_pipeline,
                    &self.shadow_pass,
                    scene,
                    scene.opaque(),
                );
            })?;
            ctx.timed_pass(timer, "cssm2-msaa copy depth", |encoder, ts| {
                let mut pass =
                    begin_color_pass(encoder, &self.color_view, &self.depth_view, None, ts);
                pass.set_pipeline(&self.copy_pipeline);
                pass.set_bind_group(0, &self.copy_bind_group, &[]);
                pass.draw(0..3, 0..1);
            })?;
        }
        if scene.translucent().next().is_some() || !has_opaque {
            ctx.timed_pass(
                timer,
                "cssm2-msaa translucent (3 channels)",
                |encoder, ts| {
                    let mut pass = begin_color_pass(
                        encoder,
                        &self.color_view,
                        &self.depth_view,
                        translucent_depth_ops(has_opaque),
                        ts,
                    );
                    pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                    scene.bind_geometry(&mut pass, 1);
                    for (pipeline, channel) in
                        self.translucent_pipelines.iter().zip(&self.channel_groups)
                    {
                        pass.set_pipeline(pipeline);
                        pass.set_bind_group(3, channel, &[]);
                        for d in scene.translucent() {
                            scene.draw(&mut pass, d, Some(2));
                        }
                    }
                },
            )?;
        }
        Ok(())
    }

    fn probe_module(&self) -> (&'static str, &'static str) {
        ("harness/probe_cssm2_msaa.wgsl", "cs_probe")
    }

    fn lit_module(&self) -> &'static str {
        "harness/lit_cssm2_msaa.wgsl"
    }

    fn lookup_layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry> {
        vec![multisampled_entry(first, visibility)]
    }

    fn lookup_entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>> {
        vec![wgpu::BindGroupEntry {
            binding: first,
            resource: wgpu::BindingResource::TextureView(&self.color_view),
        }]
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        // Multisampled textures cannot be copied to buffers: resolve (average the samples) into
        // a single-sample texture first. The picture shows the mean of each pixel's samples.
        use wgpu::TextureUsages as U;
        let resolved = shadow_texture(
            ctx,
            "cssm2-msaa resolved picture",
            self.pixels,
            1,
            1,
            self.format,
            U::RENDER_ATTACHMENT | U::COPY_SRC,
        )?;
        let resolved_view = resolved.create_view(&Default::default());
        ctx.timed_pass(
            &mut PassTimer::disabled(),
            "cssm2-msaa resolve",
            |encoder, _| {
                encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("cssm2-msaa resolve"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &self.color_view,
                        depth_slice: None,
                        resolve_target: Some(&resolved_view),
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                });
            },
        )?;
        let bytes = ctx.read_texture(&resolved, color_format_bytes(self.format).unwrap())?;
        let texels = image_io::decode_rgba(self.format, &bytes)?;
        Ok((
            self.pixels,
            self.pixels,
            image_io::depth_map_picture(&texels),
        ))
    }

    fn describe(&self) -> String {
        format!(
            "cssm2-msaa: {}x{} {:?} colour target x {SAMPLES} samples ({} bytes/sample; {}x{} equivalent) + {SAMPLES}x {:?} depth (transient)",
            self.pixels,
            self.pixels,
            self.format,
            color_format_bytes(self.format).unwrap(),
            2 * self.pixels,
            2 * self.pixels,
            SHADOW_DEPTH_FORMAT
        )
    }
}
