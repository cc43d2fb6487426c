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

mod form;
mod pipelines;
mod target;
pub mod tiles;

pub use form::{Form, FULL, MSAA, MSAA_SAMPLES};
pub use target::{
    check_color_format, color_format_bytes, color_format_depth_step, default_depth_bias_for,
};

use anyhow::{bail, Result};

use form::{passes, Pass};
use pipelines::{begin_color_pass, begin_opaque_pass, copy_depth_pipeline, min_blend};

use crate::gpu::pass::{self, ColorTarget};
use crate::gpu::resources::{bind_group, texture_entry, uniform_buffer, uniform_entry};
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::kit::mirror::Mirror;
use crate::methods::casters::{CasterPass, CasterPipelines, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::methods::opaque_casters::OpaqueCasters;
use crate::methods::options::{Cssm2Copy, MethodOptions, MAX_TAP_SCALE};
use crate::methods::resources::shadow_texture;
use crate::methods::shadow_method::{MethodCore, ShadowMethod};
use crate::methods::visibility::Visibility;
use crate::plot::image_io;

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

/// The translucent draws: for CSSM2 one pass; for CSSM2-MSAA one per channel (write mask R, G,
/// B), each with its channel uniform at group 3. Built with a depth test for scenes with opaque
/// casters and without one otherwise (a pipeline with a depth state needs a depth attachment).
struct TranslucentDraw {
    pipelines: CasterPipelines,
    channel: Option<wgpu::BindGroup>,
}

pub struct Cssm2 {
    form: &'static Form,
    passes: Vec<Pass>,
    format: wgpu::TextureFormat,
    /// Pixels per side of the colour target (half the equivalent resolution with MSAA).
    pixels: u32,
    depth_view: wgpu::TextureView,
    color: wgpu::Texture,
    copy_bind_group: wgpu::BindGroup,
    /// Depth only (then the copy pass), or depth and colour at once (`Cssm2Copy::Direct`).
    opaque: OpaqueCasters,
    copy: Cssm2Copy,
    copy_pipeline: wgpu::RenderPipeline,
    translucent: Vec<TranslucentDraw>,
    /// Lookups that skip (`--tiles`, full resolution only).
    tiles: Option<tiles::Tiles>,
    color_view: wgpu::TextureView,
    core: MethodCore,
}

impl Cssm2 {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        form: &'static Form,
    ) -> Result<Self> {
        let format = options.color_format;
        check_color_format(ctx, format)?;
        let msaa = form.multisampled();
        if msaa && ctx.info.backend == wgpu::Backend::Gl {
            bail!(
                "{}: wgpu's GL backend cannot run @builtin(sample_mask) outputs (naga writes a uint into GLSL's \
                 int[] gl_SampleMask; gfx-rs/wgpu issue 6085); use a Vulkan adapter (lavapipe: mesa-vulkan-drivers)",
                form.name
            );
        }
        let samples = form.samples;
        let pixels = options.shadow_map_size.div_ceil(form.resolution_divisor);
        let shadow_pass = ShadowPass::for_options(ctx, options);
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
        let copy_pipeline =
            copy_depth_pipeline(ctx, form.copy_module, &copy_layout, format, samples)?;

        // Depth-tested against the opaque depth when there is one; without opaque casters the
        // pass has no depth attachment at all (as an engine skipping steps 2-6 would do).
        let full = !options.plan;
        let depth_test =
            (scene.has_opaque() || full).then_some((false, wgpu::CompareFunction::Less));
        let channel_layout =
            ctx.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("Cssm2MsaaChannel"),
                    entries: &[uniform_entry::<Cssm2MsaaChannel>(
                        0,
                        wgpu::ShaderStages::FRAGMENT,
                    )],
                });
        let draws: Vec<(wgpu::ColorWrites, Option<u32>)> = if form.per_channel {
            [
                wgpu::ColorWrites::RED,
                wgpu::ColorWrites::GREEN,
                wgpu::ColorWrites::BLUE,
            ]
            .into_iter()
            .enumerate()
            .map(|(c, mask)| (mask, Some(c as u32)))
            .collect()
        } else {
            vec![(wgpu::ColorWrites::ALL, None)]
        };
        if !(options.tap_scale > 0.0 && options.tap_scale <= MAX_TAP_SCALE) {
            bail!(
                "--tap-scale {}: expected a scale in (0, {MAX_TAP_SCALE}] (1: the paper's taps)",
                options.tap_scale
            );
        }
        let tiles = (options.tile_texels > 0 && !msaa)
            .then(|| tiles::Tiles::new(ctx, pixels, options.tile_texels))
            .transpose()?;
        let (translucent_module, translucent_entry) = match &tiles {
            Some(_) => (tiles::TRANSLUCENT_MODULE, tiles::TRANSLUCENT_ENTRY),
            None => (form.translucent_module, form.translucent_entry),
        };
        let mut translucent = Vec::new();
        for (write_mask, channel) in draws {
            let pipelines = CasterPass {
                targets: vec![Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(min_blend()),
                    write_mask,
                })],
                pass_layout: match &tiles {
                    Some(t) => Some(&t.pass_layout),
                    None => channel.map(|_| &channel_layout),
                },
                depth: depth_test,
                sample_count: samples,
                // The per-channel form decides through the coverage mask, not xi.
                constants: if form.per_channel {
                    vec![]
                } else {
                    [("CSSM2_XI", options.xi as u32 as f64)]
                        .into_iter()
                        .chain(tiles.as_ref().map(tiles::Tiles::constant))
                        .collect()
                },
                ..CasterPass::depth("cssm2 translucent", translucent_module, translucent_entry)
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
        let depth_sample_view = depth.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let mut visibility = match &tiles {
            Some(t) => Visibility::new(
                ctx,
                tiles::VISIBILITY_MODULE,
                t.visibility_resources(&color_view, &depth_sample_view),
            )?,
            None => Visibility::new(
                ctx,
                form.visibility_module,
                vec![wgpu::BindingResource::TextureView(&color_view)],
            )?,
        };
        visibility.constants = vec![
            ("CSSM_JITTER", options.jitter as u32 as f64),
            ("CSSM2_FILTER", options.filter as u32 as f64),
            ("CSSM2_TAP_SCALE", options.tap_scale as f64),
        ];
        visibility
            .constants
            .extend(tiles.as_ref().map(tiles::Tiles::constant));
        let direct = (options.cssm2_copy == Cssm2Copy::Direct).then_some((
            "cssm2_opaque_color.wgsl",
            "fs_cssm2_opaque_color",
            format,
        ));
        let passes = passes(scene, options.cssm2_copy, full);
        let depth_view = depth.create_view(&Default::default());
        if tiles.is_some() && !passes.contains(&Pass::Opaque) {
            // No opaque pass ever writes it: the skipping lookup must read "nothing there".
            ctx.timed_pass(
                &mut PassTimer::disabled(),
                "cssm2 clear depth",
                |encoder, _| {
                    crate::methods::casters::begin_depth_pass(encoder, &depth_view, None);
                },
            )?;
        }
        let labels: Vec<&str> = passes
            .iter()
            .map(|&p| match (p, &tiles) {
                (Pass::Translucent, Some(_)) => {
                    "translucent (MIN blend, tile marks; lookups skip unmarked tiles)"
                }
                _ => p.plan_label(options.cssm2_copy),
            })
            .collect();
        Ok(Self {
            form,
            passes,
            format,
            pixels,
            opaque: OpaqueCasters::new(ctx, &shadow_pass, scene, options, samples, direct)?,
            copy: options.cssm2_copy,
            depth_view,
            color,
            copy_bind_group,
            copy_pipeline,
            translucent,
            tiles,
            color_view,
            core: MethodCore::new(form.name, options, scene, &labels, shadow_pass, visibility),
        })
    }

    fn msaa(&self) -> bool {
        self.form.multisampled()
    }

    /// The colour target's texels (per channel the stochastic depth, alpha the nearest caster),
    /// row by row; CSSM2 only (a multisampled target cannot be copied out).
    pub fn read_texels(&self, ctx: &GpuContext) -> Result<(u32, Vec<[f32; 4]>)> {
        if self.msaa() {
            bail!(
                "{}: the multisampled map cannot be read texel by texel",
                self.form.name
            );
        }
        let bytes = ctx.read_texture(&self.color, color_format_bytes(self.format).unwrap())?;
        Ok((self.pixels, image_io::decode_rgba(self.format, &bytes)?))
    }
}

impl ShadowMethod for Cssm2 {
    fn core(&self) -> &MethodCore {
        &self.core
    }

    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        let opaque = self.passes.contains(&Pass::Opaque);
        for &pass in &self.passes {
            let label = format!("{} {}", self.form.name, pass.label(self.copy));
            ctx.timed_pass(timer, &label, |encoder, ts| match pass {
                Pass::Opaque => {
                    let color = (self.copy == Cssm2Copy::Direct).then_some(&self.color_view);
                    let mut pass = begin_opaque_pass(encoder, color, &self.depth_view, ts);
                    self.opaque.draw(&mut pass, &self.core.shadow_pass, scene);
                }
                Pass::Copy => {
                    let mut pass = begin_color_pass(encoder, &self.color_view, None, ts);
                    pass.set_pipeline(&self.copy_pipeline);
                    pass.set_bind_group(0, &self.copy_bind_group, &[]);
                    pass.draw(0..3, 0..1);
                }
                Pass::Translucent => {
                    // Read-only over the opaque depth; without opaque casters no depth
                    // attachment, and the colour target is cleared to 1.0 (no occluder) here.
                    let depth = opaque.then_some(&self.depth_view);
                    if let Some(tiles) = &self.tiles {
                        tiles.clear(encoder);
                    }
                    let mut pass = begin_color_pass(encoder, &self.color_view, depth, ts);
                    pass.set_bind_group(0, &self.core.shadow_pass.bind_group, &[]);
                    if let Some(tiles) = &self.tiles {
                        tiles.bind(&mut pass);
                    }
                    for draw in &self.translucent {
                        if let Some(channel) = &draw.channel {
                            pass.set_bind_group(3, channel, &[]);
                        }
                        draw.pipelines
                            .draw(&mut pass, &self.core.shadow_pass, scene, None);
                    }
                }
            })?;
        }
        Ok(())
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
                    let target = ColorTarget {
                        resolve: Some(&resolved_view),
                        ..ColorTarget::load(&self.color_view)
                    };
                    pass::begin(encoder, "cssm2-msaa resolve", &[target], None, None);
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

    fn depth_step(&self) -> f32 {
        color_format_depth_step(self.format)
    }

    fn describe(&self) -> String {
        let bytes = color_format_bytes(self.format).unwrap();
        if self.msaa() {
            format!(
                "{}: {p}x{p} {:?} colour target x {s} samples ({bytes} bytes/sample; {e}x{e} equivalent) + {s}x {:?} depth (transient)",
                self.form.name,
                self.format,
                SHADOW_DEPTH_FORMAT,
                p = self.pixels,
                s = self.form.samples,
                e = self.form.resolution_divisor * self.pixels
            )
        } else {
            let depth = match &self.tiles {
                Some(t) => format!(
                    "depth (read by the lookups that skip, {}x{} tiles)",
                    t.texels, t.texels
                ),
                None => "depth (transient)".to_string(),
            };
            format!(
                "{}: {p}x{p} {:?} colour target ({bytes} bytes/texel) + {:?} {depth}",
                self.form.name,
                self.format,
                SHADOW_DEPTH_FORMAT,
                p = self.pixels
            )
        }
    }
}
