//! The "opaque depth map + transmittance colour map" baselines (wgsl/transmittance_product.wgsl,
//! looked up with wgsl/visibility_tinted.wgsl):
//! - `gos04`, Gosselin et al. 2004: the colour map multiplies every transmitter as seen from the
//!   light, with no depth test, as a coloured gobo in front of the light (Figure 4b: the whole
//!   shaft is tinted, points in front of a transmitter too).
//! - `fil09`, StarCraft II (Filion and McNaughton 2008): the same product restricted by a depth
//!   test to transmitters nearer the light than the opaque depth. It tints a translucent receiver
//!   by its own colour and by every layer below the nearest opaque caster.
//!
//! Both colour maps are Rgba8Unorm (the paper's 8 bits per channel).

use anyhow::Result;

use super::options::MethodOptions;
use super::resources::{linear_sampler, shadow_texture, PcfDepthMap};
use super::shadow_method::{MethodCore, ShadowMethod};
use super::visibility::Visibility;
use crate::gpu::pass::{self, ColorTarget, DepthTarget};
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::casters::{CasterPass, CasterPipelines, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::methods::opaque_casters::OpaqueDepth;

/// The passes it runs, for the plan.
const PASSES: &[&str] = &["opaque depth", "transmittance colour"];

/// One form of the transmittance-product method: whether transmitters are depth tested.
pub struct Form {
    /// The `--algo` name.
    pub name: &'static str,
    /// Only transmitters nearer the light than the opaque depth multiply in (Fil09), or all.
    pub depth_tested: bool,
    /// Which transmitters the colour map holds, for reports.
    pub about: &'static str,
}

/// Gosselin 2004: the product of every transmitter, regardless of depth.
pub const GOS04: Form = Form {
    name: "gos04",
    depth_tested: false,
    about: "all transmitters, no depth test",
};

/// StarCraft II (Filion 2008): the product of the transmitters nearer than the opaque depth.
pub const FIL09: Form = Form {
    name: "fil09",
    depth_tested: true,
    about: "transmitters nearer than the opaque depth",
};

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct Tinted {
    form: &'static Form,
    map: PcfDepthMap,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    opaque: OpaqueDepth,
    product: CasterPipelines,
    core: MethodCore,
}

impl Tinted {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        form: &'static Form,
    ) -> Result<Self> {
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::for_options(ctx, options);
        use wgpu::TextureUsages as U;
        let map = PcfDepthMap::new(ctx, "opaque depth map", size, 1)?;
        let color = shadow_texture(
            ctx,
            "transmittance colour map",
            size,
            1,
            1,
            COLOR_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
        )?;
        let multiply = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Zero,
            dst_factor: wgpu::BlendFactor::Src,
            operation: wgpu::BlendOperation::Add,
        };
        let product = CasterPass {
            targets: vec![Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: Some(wgpu::BlendState {
                    color: multiply,
                    alpha: multiply,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            depth: form
                .depth_tested
                .then_some((false, wgpu::CompareFunction::Less)),
            ..CasterPass::depth(
                "transmittance product",
                "transmittance_product.wgsl",
                "fs_transmittance_product",
            )
        }
        .build(ctx, &shadow_pass, scene)?;
        let color_view = color.create_view(&Default::default());
        let linear = linear_sampler(ctx);
        let mut entries = map.visibility_resources();
        entries.push(wgpu::BindingResource::TextureView(&color_view));
        entries.push(wgpu::BindingResource::Sampler(&linear));
        let visibility = Visibility::new(ctx, "visibility_tinted.wgsl", entries)?;
        Ok(Self {
            form,
            map,
            color_view,
            color,
            opaque: OpaqueDepth::new(ctx, &shadow_pass, scene, options)?,
            product,
            core: MethodCore::new(form.name, options, scene, PASSES, shadow_pass, visibility),
        })
    }
}

impl ShadowMethod for Tinted {
    fn core(&self) -> &MethodCore {
        &self.core
    }

    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        let name = self.name();
        ctx.timed_pass(timer, &format!("{name} opaque depth"), |encoder, ts| {
            // The pass ends when the returned pass is dropped.
            self.opaque.begin(
                encoder,
                &self.map.layers[0],
                ts,
                &self.core.shadow_pass,
                scene,
            );
        })?;
        ctx.timed_pass(
            timer,
            &format!("{name} transmittance colour"),
            |encoder, ts| {
                // Fil09 tests against the opaque depth (read-only); Gos04 has no depth at all.
                let depth = self
                    .form
                    .depth_tested
                    .then(|| DepthTarget::ReadOnly(&self.map.layers[0]));
                let mut pass = pass::begin(
                    encoder,
                    "transmittance colour",
                    &[ColorTarget::clear(&self.color_view, wgpu::Color::WHITE)],
                    depth,
                    ts,
                );
                pass.set_bind_group(0, &self.core.shadow_pass.bind_group, &[]);
                self.product
                    .draw(&mut pass, &self.core.shadow_pass, scene, None);
            },
        )
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        let depths = self.map.read(ctx, 0)?;
        let colors: Vec<[f32; 4]> = ctx
            .read_texture(&self.color, 4)?
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]].map(|v| v as f32 / 255.0))
            .collect();
        Ok(self.map.picture(&depths, Some(&colors)))
    }

    fn describe(&self) -> String {
        format!(
            "{}: {}x{} {:?} opaque depth + {:?} transmittance product ({}), 8 bytes/texel; 9-tap PCF",
            self.name(),
            self.map.size,
            self.map.size,
            SHADOW_DEPTH_FORMAT,
            COLOR_FORMAT,
            self.form.about
        )
    }
}
