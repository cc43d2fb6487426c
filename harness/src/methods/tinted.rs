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

use super::{
    depth_picture, linear_sampler, shadow_texture, MethodOptions, PcfDepthMap, ShadowMethod,
    Visibility,
};
use crate::casters::{
    begin_depth_pass, draw_opaque, opaque_depth_pipeline, CasterPass, CasterPipelines, ShadowLight,
    ShadowPass, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    Gos04,
    Fil09,
}

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub struct Tinted {
    plan: super::Plan,
    variant: Variant,
    shadow_pass: ShadowPass,
    map: PcfDepthMap,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    opaque_pipeline: wgpu::RenderPipeline,
    product: CasterPipelines,
    visibility: Visibility,
}

impl Tinted {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        variant: Variant,
    ) -> Result<Self> {
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::new(ctx).with_culling(options.plan);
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
            label: "transmittance product",
            module: "transmittance_product.wgsl",
            fragment_entry: "fs_transmittance_product",
            targets: vec![Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: Some(wgpu::BlendState {
                    color: multiply,
                    alpha: multiply,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            pass_layout: None,
            depth: match variant {
                Variant::Gos04 => None,
                Variant::Fil09 => Some((false, wgpu::CompareFunction::Less)),
            },
            sample_count: 1,
            constants: vec![],
        }
        .build(ctx, &shadow_pass, scene)?;
        let color_view = color.create_view(&Default::default());
        let linear = linear_sampler(ctx);
        let mut entries = map.visibility_entries();
        entries.push((
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            wgpu::BindingResource::TextureView(&color_view),
        ));
        entries.push((
            wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            wgpu::BindingResource::Sampler(&linear),
        ));
        let visibility = Visibility::new(ctx, "visibility_tinted.wgsl", entries)?;
        let name = match variant {
            Variant::Gos04 => "gos04",
            Variant::Fil09 => "fil09",
        };
        Ok(Self {
            plan: super::Plan::new(
                options,
                scene,
                name,
                &["opaque depth", "transmittance colour"],
            ),
            variant,
            map,
            color_view,
            color,
            opaque_pipeline: opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?,
            product,
            shadow_pass,
            visibility,
        })
    }
}

impl ShadowMethod for Tinted {
    fn name(&self) -> &'static str {
        match self.variant {
            Variant::Gos04 => "gos04",
            Variant::Fil09 => "fil09",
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
        ctx.timed_pass(timer, &format!("{name} opaque depth"), |encoder, ts| {
            let mut pass = begin_depth_pass(encoder, &self.map.layers[0], ts);
            draw_opaque(
                &mut pass,
                &self.opaque_pipeline,
                &self.shadow_pass,
                scene,
                scene.opaque(),
            );
        })?;
        ctx.timed_pass(
            timer,
            &format!("{name} transmittance colour"),
            |encoder, ts| {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("transmittance colour"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &self.color_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    // Fil09 tests against the opaque depth (read-only); Gos04 has no depth at all.
                    depth_stencil_attachment: (self.variant == Variant::Fil09).then_some(
                        wgpu::RenderPassDepthStencilAttachment {
                            view: &self.map.layers[0],
                            depth_ops: None,
                            stencil_ops: None,
                        },
                    ),
                    timestamp_writes: ts,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_bind_group(0, &self.shadow_pass.bind_group, &[]);
                self.product.draw(&mut pass, &self.shadow_pass, scene, None);
            },
        )
    }

    fn visibility(&self) -> &Visibility {
        &self.visibility
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        let depths = self.map.read(ctx, 0)?;
        let colors: Vec<[f32; 4]> = ctx
            .read_texture(&self.color, 4)?
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]].map(|v| v as f32 / 255.0))
            .collect();
        Ok((
            self.map.size,
            self.map.size,
            depth_picture(&depths, Some(&colors)),
        ))
    }

    fn plan(&self) -> &super::Plan {
        &self.plan
    }
    fn depth_step(&self) -> f32 {
        super::FLOAT32_DEPTH_STEP
    }

    fn describe(&self) -> String {
        format!(
            "{}: {}x{} {:?} opaque depth + {:?} transmittance product ({}), 8 bytes/texel; 9-tap PCF",
            self.name(),
            self.map.size,
            self.map.size,
            SHADOW_DEPTH_FORMAT,
            COLOR_FORMAT,
            match self.variant {
                Variant::Gos04 => "all transmitters, no depth test",
                Variant::Fil09 => "transmitters nearer than the opaque depth",
            }
        )
    }
}
