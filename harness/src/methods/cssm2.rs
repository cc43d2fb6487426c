//! CSSM2 (paper sec. 3.3-3.4) and CSSM2-MSAA (sec. 3.5), one implementation.
//!
//! CSSM2 packs the three depth buffers of CSSM1 into one RGB colour target. Passes: opaque depth
//! (wgsl/shadow_depth_opaque.wgsl); a full-screen copy of that depth into all colour channels
//! (wgsl/cssm2_copy_depth.wgsl); the translucent casters min-blended over it
//! (wgsl/cssm2_translucent.wgsl) with the depth buffer attached read-only. The copy has a pass of
//! its own: sampling a depth texture while it is attached, even read-only, is refused by wgpu's GL
//! backend. Passes the scene does not need are skipped: without opaque casters there is no depth
//! pass and no copy (the translucent pass clears the colour target to 1.0); without translucent
//! casters no blending pass.
//!
//! CSSM2-MSAA renders the same passes at half the resolution per axis with 4 samples per pixel,
//! as many stochastic decisions as the full-resolution map at a quarter of the fragments. The
//! copy runs per sample (wgsl/cssm2_copy_depth_msaa.wgsl); the translucent decision is made per
//! sample through the coverage mask (wgsl/cssm2_translucent_msaa.wgsl). One mask serves all
//! channels while CSSM2 decides each channel on its own, so the translucent casters are drawn
//! once per channel with that channel's write mask. The lookup (wgsl/cssm2_msaa_lookup.wgsl)
//! places the 13 taps in full-resolution texels and reads, for each, the sample in its quadrant.

use anyhow::{bail, Result};

use super::{shadow_texture, Cssm2Copy, MethodOptions, ShadowMethod, Visibility};
use crate::casters::{
    draw_opaque, opaque_pipeline, CasterPass, CasterPipelines, ShadowLight, ShadowPass,
    SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::{bind_group, texture_entry, uniform_buffer, uniform_layout_entry, GpuScene};
use crate::image_io;
use crate::mirror::Mirror;

/// Samples per pixel of CSSM2-MSAA (4x is what lavapipe, and every WebGPU device, supports).
pub const MSAA_SAMPLES: u32 = 4;

/// `Cssm2MsaaChannel` of wgsl/cssm2_translucent_msaa.wgsl, padded to a 16-byte uniform.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Cssm2MsaaChannel {
    channel: u32,
    sample_count: u32,
    _pad: [u32; 2],
}

pub fn mirrors() -> Vec<Mirror> {
    vec![
        crate::mirror!(Cssm2MsaaChannel => "Cssm2MsaaChannel" in "cssm2_translucent_msaa.wgsl" {
            "channel": channel, "sample_count": sample_count,
        }),
    ]
}

/// Colour-target formats CSSM2 supports, with bytes per texel.
pub fn color_format_bytes(format: wgpu::TextureFormat) -> Option<u32> {
    match format {
        wgpu::TextureFormat::Rgba16Float => Some(8),
        wgpu::TextureFormat::Rgb10a2Unorm => Some(4),
        wgpu::TextureFormat::Rgba32Float => Some(16),
        _ => None,
    }
}

/// The largest rounding of a depth in [0.5, 1] stored in `format`: half-float keeps 11
/// significant bits (2^-11 steps there, rounded to nearest: half a step), Rgb10a2Unorm 10 bits
/// and truncates (a whole step, 1/1023), Rgba32Float 24 bits.
pub fn color_format_depth_step(format: wgpu::TextureFormat) -> f32 {
    match format {
        wgpu::TextureFormat::Rgba16Float => 0.5 / 2048.0,
        wgpu::TextureFormat::Rgb10a2Unorm => 1.0 / 1023.0,
        _ => super::FLOAT32_DEPTH_STEP,
    }
}

/// CSSM2's default constant depth bias on a `format` colour target (what
/// `methods::default_depth_bias` gives a CSSM2 method with that target), for CPU models of
/// its lookup.
pub fn default_depth_bias_for(format: wgpu::TextureFormat) -> f32 {
    super::depth_bias_for_step(color_format_depth_step(format))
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

/// The MIN blend of the translucent pass (paper: glBlendEquation(MIN), glBlendFunc(ONE, ONE)).
fn min_blend() -> wgpu::BlendState {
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

/// The translucent draws: for CSSM2 one pass; for CSSM2-MSAA one per channel (write mask R, G,
/// B), each with its channel uniform at group 3. Built with a depth test for scenes with opaque
/// casters and without one otherwise (a pipeline with a depth state needs a depth attachment).
struct TranslucentDraw {
    pipelines: CasterPipelines,
    channel: Option<wgpu::BindGroup>,
}

pub struct Cssm2 {
    plan: super::Plan,
    format: wgpu::TextureFormat,
    /// 1 for CSSM2, MSAA_SAMPLES for CSSM2-MSAA.
    samples: u32,
    /// Pixels per side of the colour target (half the equivalent resolution with MSAA).
    pixels: u32,
    shadow_pass: ShadowPass,
    depth_view: wgpu::TextureView,
    color: wgpu::Texture,
    copy_bind_group: wgpu::BindGroup,
    /// Depth only (then the copy pass), or depth and colour at once (`Cssm2Copy::Direct`).
    opaque_pipeline: wgpu::RenderPipeline,
    copy: Cssm2Copy,
    copy_pipeline: wgpu::RenderPipeline,
    translucent: Vec<TranslucentDraw>,
    color_view: wgpu::TextureView,
    visibility: Visibility,
}

impl Cssm2 {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        msaa: bool,
    ) -> Result<Self> {
        let format = options.color_format;
        check_color_format(ctx, format)?;
        if msaa && ctx.info.backend == wgpu::Backend::Gl {
            bail!(
                "cssm2-msaa: wgpu's GL backend cannot run @builtin(sample_mask) outputs (naga writes a uint into GLSL's \
                 int[] gl_SampleMask; gfx-rs/wgpu issue 6085); use a Vulkan adapter (lavapipe: mesa-vulkan-drivers)"
            );
        }
        let (samples, pixels) = if msaa {
            (MSAA_SAMPLES, options.shadow_map_size.div_ceil(2))
        } else {
            (1, options.shadow_map_size)
        };
        let shadow_pass = ShadowPass::new(ctx).with_culling(options.plan);
        use wgpu::TextureUsages as U;
        let copy_src = if msaa { U::empty() } else { U::COPY_SRC };
        let depth = shadow_texture(
            ctx,
            "cssm2 opaque depth",
            pixels,
            1,
            samples,
            SHADOW_DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        )?;
        let color = shadow_texture(
            ctx,
            "cssm2 colour shadow map",
            pixels,
            1,
            samples,
            format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | copy_src,
        )?;

        let copy_layout = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("cssm2 copy depth"),
                entries: &[texture_entry(0, wgpu::ShaderStages::FRAGMENT, false, msaa)],
            });
        let copy_bind_group = ctx.checked("cssm2 copy-depth bind group", || {
            let depth_sample_view = depth.create_view(&wgpu::TextureViewDescriptor {
                aspect: wgpu::TextureAspect::DepthOnly,
                ..Default::default()
            });
            bind_group(
                &ctx.device,
                "cssm2 copy depth",
                &copy_layout,
                &[wgpu::BindingResource::TextureView(&depth_sample_view)],
            )
        })?;
        let copy_module = if msaa {
            "cssm2_copy_depth_msaa.wgsl"
        } else {
            "cssm2_copy_depth.wgsl"
        };
        let copy_pipeline = copy_depth_pipeline(ctx, copy_module, &copy_layout, format, samples)?;

        // Depth-tested against the opaque depth when there is one; without opaque casters the
        // pass has no depth attachment at all (as an engine skipping steps 2-6 would do).
        let full = !options.plan;
        let depth_test =
            (scene.has_opaque() || full).then_some((false, wgpu::CompareFunction::Less));
        let channel_layout =
            ctx.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("Cssm2MsaaChannel"),
                    entries: &[uniform_layout_entry(0, wgpu::ShaderStages::FRAGMENT)],
                });
        let passes: Vec<(&str, &str, wgpu::ColorWrites, Option<u32>)> = if msaa {
            [
                wgpu::ColorWrites::RED,
                wgpu::ColorWrites::GREEN,
                wgpu::ColorWrites::BLUE,
            ]
            .into_iter()
            .enumerate()
            .map(|(c, mask)| {
                (
                    "cssm2_translucent_msaa.wgsl",
                    "fs_cssm2_translucent_msaa",
                    mask,
                    Some(c as u32),
                )
            })
            .collect()
        } else {
            vec![(
                "cssm2_translucent.wgsl",
                "fs_cssm2_translucent",
                wgpu::ColorWrites::ALL,
                None,
            )]
        };
        let mut translucent = Vec::new();
        for (module, entry, write_mask, channel) in passes {
            let pipelines = CasterPass {
                label: "cssm2 translucent",
                module,
                fragment_entry: entry,
                targets: vec![Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(min_blend()),
                    write_mask,
                })],
                pass_layout: channel.map(|_| &channel_layout),
                depth: depth_test,
                sample_count: samples,
                constants: if msaa {
                    vec![]
                } else {
                    vec![("CSSM2_XI", options.xi as u32 as f64)]
                },
            }
            .build(ctx, &shadow_pass, scene)?;
            let channel = channel.map(|c| {
                let buffer = uniform_buffer(
                    ctx,
                    "Cssm2MsaaChannel",
                    bytemuck::bytes_of(&Cssm2MsaaChannel {
                        channel: c,
                        sample_count: samples,
                        _pad: [0; 2],
                    }),
                );
                bind_group(
                    &ctx.device,
                    "Cssm2MsaaChannel",
                    &channel_layout,
                    &[buffer.as_entire_binding()],
                )
            });
            translucent.push(TranslucentDraw { pipelines, channel });
        }

        let color_view = color.create_view(&Default::default());
        let mut visibility = Visibility::new(
            ctx,
            if msaa {
                "visibility_cssm2_msaa.wgsl"
            } else {
                "visibility_cssm2.wgsl"
            },
            vec![(
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: msaa,
                },
                wgpu::BindingResource::TextureView(&color_view),
            )],
        )?;
        visibility.constants = vec![
            ("CSSM_JITTER", options.jitter as u32 as f64),
            ("CSSM2_FILTER", options.filter as u32 as f64),
        ];
        let direct = (options.cssm2_copy == Cssm2Copy::Direct).then_some((
            "cssm2_opaque_color.wgsl",
            "fs_cssm2_opaque_color",
            format,
        ));
        let name = if msaa { "cssm2-msaa" } else { "cssm2" };
        let mut passes = Vec::new();
        if scene.has_opaque() || full {
            passes.push(match options.cssm2_copy {
                Cssm2Copy::Direct => "opaque depth + colour",
                Cssm2Copy::Pass => "opaque depth, copy depth",
            });
        }
        if scene.has_translucent() || !scene.has_opaque() || full {
            passes.push("translucent (MIN blend)");
        }
        Ok(Self {
            plan: super::Plan::new(options, scene, name, &passes),
            format,
            samples,
            pixels,
            opaque_pipeline: opaque_pipeline(ctx, &shadow_pass, scene, samples, direct)?,
            copy: options.cssm2_copy,
            shadow_pass,
            depth_view: depth.create_view(&Default::default()),
            color,
            copy_bind_group,
            copy_pipeline,
            translucent,
            color_view,
            visibility,
        })
    }

    fn msaa(&self) -> bool {
        self.samples > 1
    }

    /// The colour target's texels (per channel the stochastic depth, alpha the nearest caster),
    /// row by row; CSSM2 only (a multisampled target cannot be copied out).
    pub fn read_texels(&self, ctx: &GpuContext) -> Result<(u32, Vec<[f32; 4]>)> {
        if self.msaa() {
            bail!("cssm2-msaa: the multisampled map cannot be read texel by texel");
        }
        let bytes = ctx.read_texture(&self.color, color_format_bytes(self.format).unwrap())?;
        Ok((self.pixels, image_io::decode_rgba(self.format, &bytes)?))
    }
}

/// The full-screen depth-to-colour copy pipeline of kit module `module` (entry points
/// vs_<stem>, fs_<stem>).
fn copy_depth_pipeline(
    ctx: &GpuContext,
    module: &str,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
    samples: u32,
) -> Result<wgpu::RenderPipeline> {
    let shader = ctx.shader(&[module])?;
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

/// The opaque pass: the depth buffer cleared to 1.0, and (direct mode) the colour target too.
fn begin_opaque_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color_view: Option<&wgpu::TextureView>,
    depth_view: &wgpu::TextureView,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = color_view
        .iter()
        .map(|view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("cssm2 opaque"),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth_view,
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

/// A render pass into the colour target: the copy (no depth, clears the target to 1.0), or the
/// translucent casters (`depth` attached read-only, the copy's result loaded; without opaque
/// casters no depth and the target cleared to 1.0).
fn begin_color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color_view: &wgpu::TextureView,
    depth: Option<&wgpu::TextureView>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("cssm2 colour"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if depth.is_some() {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::WHITE)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: depth.map(|view| wgpu::RenderPassDepthStencilAttachment {
                view,
                depth_ops: None,
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime()
}

impl ShadowMethod for Cssm2 {
    fn name(&self) -> &'static str {
        if self.msaa() {
            "cssm2-msaa"
        } else {
            "cssm2"
        }
    }

    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.shadow_pass.update(ctx, light, seed);
        let name = self.name();
        let full = !self.plan.enabled;
        let has_opaque = scene.has_opaque() || full;
        if has_opaque {
            let direct = self.copy == Cssm2Copy::Direct;
            let label = if direct {
                "opaque depth + colour"
            } else {
                "opaque depth"
            };
            ctx.timed_pass(timer, &format!("{name} {label}"), |encoder, ts| {
                let color = direct.then_some(&self.color_view);
                let mut pass = begin_opaque_pass(encoder, color, &self.depth_view, ts);
                draw_opaque(
                    &mut pass,
                    &self.opaque_pipeline,
                    &self.shadow_pass,
                    scene,
                    scene.opaque(),
                );
            })?;
            if !direct {
                ctx.timed_pass(timer, &format!("{name} copy depth"), |encoder, ts| {
                    let mut pass = begin_color_pass(encoder, &self.color_view, None, ts);
                    pass.set_pipeline(&self.copy_pipeline);
                    pass.set_bind_group(0, &self.copy_bind_group, &[]);
                    pass.draw(0..3, 0..1);
                })?;
            }
        }
        if scene.has_translucent() || !has_opaque || full {
            // Read-only over the opaque depth; without opaque casters no depth attachment, and
            // the colour target is cleared to 1.0 (no occluder) here.
            let depth = has_opaque.then_some(&self.depth_view);
            ctx.timed_pass(timer, &format!("{name} translucent"), |encoder, ts| {
                let mut pass = begin_color_pass(encoder, &self.color_view, depth, ts);
                pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                for draw in &self.translucent {
                    if let Some(channel) = &draw.channel {
                        pass.set_bind_group(3, channel, &[]);
                    }
                    draw.pipelines
                        .draw(&mut pass, &self.shadow_pass, scene, None);
                }
            })?;
        }
        Ok(())
    }

    fn visibility(&self) -> &Visibility {
        &self.visibility
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        let bytes_per_texel = color_format_bytes(self.format).unwrap();
        let bytes = if self.msaa() {
            // Multisampled textures cannot be copied to buffers: resolve (average the samples)
            // into a single-sample texture first. The picture shows each pixel's mean.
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
            ctx.read_texture(&resolved, bytes_per_texel)?
        } else {
            ctx.read_texture(&self.color, bytes_per_texel)?
        };
        let texels = image_io::decode_rgba(self.format, &bytes)?;
        Ok((
            self.pixels,
            self.pixels,
            image_io::depth_map_picture(&texels),
        ))
    }

    fn plan(&self) -> &super::Plan {
        &self.plan
    }
    fn depth_step(&self) -> f32 {
        color_format_depth_step(self.format)
    }

    fn describe(&self) -> String {
        let bytes = color_format_bytes(self.format).unwrap();
        if self.msaa() {
            format!(
                "cssm2-msaa: {p}x{p} {:?} colour target x {s} samples ({bytes} bytes/sample; {e}x{e} equivalent) + {s}x {:?} depth (transient)",
                self.format,
                SHADOW_DEPTH_FORMAT,
                p = self.pixels,
                s = self.samples,
                e = 2 * self.pixels
            )
        } else {
            format!(
                "cssm2: {p}x{p} {:?} colour target ({bytes} bytes/texel) + {:?} depth (transient)",
                self.format,
                SHADOW_DEPTH_FORMAT,
                p = self.pixels
            )
        }
    }
}
