//! The one-depth-map baselines, both looked up with the paper's 9-tap PCF (wgsl/pcf9_lookup.wgsl):
//! - `wil78`, Williams 1978: the classic shadow map. Translucent casters are rendered as opaque
//!   (so glass casts black shadows) unless `wil78_ignore_translucent`, which leaves them out
//!   (glass casts no shadow at all).
//! - `end10`, Enderton et al. 2010: the stochastic transparency shadow map. Translucent casters
//!   write depth with probability rho = (1 - t_mono) alpha (wgsl/stochastic_depth.wgsl), where
//!   t_mono = (t_r + t_g + t_b) / 3 is the kit's reduction of t to one number (the transmitted
//!   fraction of white light); the shadow is colourless by construction.

use anyhow::Result;
use glam::Mat4;

use super::{
    begin_depth_pass, depth_picture, draw_opaque, draw_stochastic, opaque_depth_pipeline,
    stochastic_depth_pipeline, MethodOptions, PcfDepthMap, ShadowMethod, ShadowPass,
    StochasticCaster, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    Wil78,
    End10,
}

pub struct PcfDepth {
    variant: Variant,
    include_translucent: bool,
    shadow_pass: ShadowPass,
    map: PcfDepthMap,
    opaque_pipeline: wgpu::RenderPipeline,
    /// End10 only: the stochastic pipeline and one monochrome caster group per material.
    stochastic: Option<(wgpu::RenderPipeline, Vec<wgpu::BindGroup>)>,
}

/// End10's monochrome transmission: the mean of t over the RGB channels.
pub fn monochrome_transmission(t: glam::Vec3) -> f32 {
    (t.x + t.y + t.z) / 3.0
}

impl PcfDepth {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        variant: Variant,
    ) -> Result<Self> {
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::new(ctx);
        let map = PcfDepthMap::new(ctx, "depth shadow map", size, 1)?;
        let opaque_pipeline = opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?;
        let stochastic = match variant {
            Variant::Wil78 => None,
            Variant::End10 => {
                let pipeline = stochastic_depth_pipeline(ctx, &shadow_pass, scene)?;
                let groups = scene
                    .materials
                    .iter()
                    .enumerate()
                    .map(|(i, m)| {
                        let caster = StochasticCaster {
                            transmission: monochrome_transmission(m.transmission),
                            alpha: m.alpha,
                            wavelength: 0,
                            _pad: 0,
                        };
                        scene.material_bind_group_with(
                            ctx,
                            i,
                            "end10 caster",
                            bytemuck::bytes_of(&caster),
                        )
                    })
                    .collect();
                Some((pipeline, groups))
            }
        };
        Ok(Self {
            variant,
            include_translucent: !options.wil78_ignore_translucent,
            shadow_pass,
            map,
            opaque_pipeline,
            stochastic,
        })
    }
}

impl ShadowMethod for PcfDepth {
    fn name(&self) -> &'static str {
        match self.variant {
            Variant::Wil78 => "wil78",
            Variant::End10 => "end10",
        }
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
        let name = format!("{} depth", self.name());
        ctx.timed_pass(timer, &name, |encoder, ts| {
            let mut pass = begin_depth_pass(encoder, &self.map.layers[0], ts);
            let casters = scene.draws.iter().filter(|d| {
                !d.translucent || (self.variant == Variant::Wil78 && self.include_translucent)
            });
            draw_opaque(
                &mut pass,
                &self.opaque_pipeline,
                &self.shadow_pass,
                scene,
                casters,
            );
            if let Some((pipeline, groups)) = &self.stochastic {
                draw_stochastic(&mut pass, pipeline, &self.shadow_pass, scene, groups);
            }
        })
    }

    fn probe_module(&self) -> (&'static str, &'static str) {
        ("harness/probe_pcf9.wgsl", "cs_probe")
    }

    fn lit_module(&self) -> &'static str {
        "harness/lit_pcf9.wgsl"
    }

    fn lookup_layout_entries(
        &self,
        first: u32,
        visibility: wgpu::ShaderStages,
    ) -> Vec<wgpu::BindGroupLayoutEntry> {
        self.map.layout_entries(first, visibility)
    }

    fn lookup_entries(&self, first: u32) -> Vec<wgpu::BindGroupEntry<'_>> {
        self.map.entries(first)
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        Ok((
            self.map.size,
            self.map.size,
            depth_picture(&self.map.read(ctx, 0)?, None),
        ))
    }

    fn describe(&self) -> String {
        let what = match (self.variant, self.include_translucent) {
            (Variant::Wil78, true) => "translucent casters rendered opaque",
            (Variant::Wil78, false) => "translucent casters ignored",
            (Variant::End10, _) => "stochastic translucent casters, t_mono = mean(t)",
        };
        format!(
            "{}: {}x{} {:?} depth map, 4 bytes/texel ({what}); 9-tap PCF",
            self.name(),
            self.map.size,
            self.map.size,
            SHADOW_DEPTH_FORMAT
        )
    }
}
