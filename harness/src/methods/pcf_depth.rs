//! The one-depth-map baselines, both looked up with the paper's 9-tap PCF (visibility_pcf9.wgsl):
//! - `wil78`, Williams 1978: the classic shadow map. Translucent casters are rendered as opaque
//!   wherever they have any coverage (wgsl/shadow_depth_cutout.wgsl: glass casts black shadows,
//!   cut-out holes stay holes) unless `wil78_ignore_translucent`, which leaves them out.
//! - `end10`, Enderton et al. 2010: the stochastic transparency shadow map. Translucent casters
//!   write depth with probability rho = (1 - t_mono) alpha (wgsl/stochastic_depth.wgsl), where
//!   t_mono = (t_r + t_g + t_b) / 3 is the kit's reduction of t to one number (the transmitted
//!   fraction of white light); the shadow is colourless by construction.

use anyhow::Result;

use super::cssm1::StochasticDepthPass;
use super::{depth_picture, MethodOptions, PcfDepthMap, ShadowMethod, Visibility};
use crate::casters::{
    begin_depth_pass, draw_opaque, opaque_depth_pipeline, CasterPass, CasterPipelines, ShadowLight,
    ShadowPass, SHADOW_DEPTH_FORMAT,
};
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    Wil78,
    End10,
}

pub struct PcfDepth {
    plan: super::Plan,
    variant: Variant,
    shadow_pass: ShadowPass,
    map: PcfDepthMap,
    opaque_pipeline: wgpu::RenderPipeline,
    /// The translucent casters' depth pass (cut-out for Wil78, stochastic for End10) and its
    /// group 3; None when Wil78 ignores them.
    translucent: Option<(CasterPipelines, Option<wgpu::BindGroup>)>,
    visibility: Visibility,
}

impl PcfDepth {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        variant: Variant,
    ) -> Result<Self> {
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::new(ctx).with_culling(options.plan);
        let map = PcfDepthMap::new(ctx, "depth shadow map", size, 1)?;
        let opaque_pipeline = opaque_depth_pipeline(ctx, &shadow_pass, scene, 1)?;
        let depth = Some((true, wgpu::CompareFunction::Less));
        let translucent = match variant {
            Variant::Wil78 if options.wil78_ignore_translucent => None,
            Variant::Wil78 => Some((
                CasterPass {
                    label: "wil78 translucent as opaque",
                    module: "shadow_depth_cutout.wgsl",
                    fragment_entry: "fs_shadow_depth_cutout",
                    targets: vec![],
                    pass_layout: None,
                    depth,
                    sample_count: 1,
                    constants: vec![],
                }
                .build(ctx, &shadow_pass, scene)?,
                None,
            )),
            Variant::End10 => {
                let (layout, group) = StochasticDepthPass {
                    transmission_weights: [1.0 / 3.0; 3],
                    stream: 0,
                }
                .group(ctx);
                Some((
                    CasterPass {
                        label: "end10 stochastic depth",
                        module: "stochastic_depth.wgsl",
                        fragment_entry: "fs_stochastic_depth",
                        targets: vec![],
                        pass_layout: Some(&layout),
                        depth,
                        sample_count: 1,
                        constants: vec![],
                    }
                    .build(ctx, &shadow_pass, scene)?,
                    Some(group),
                ))
            }
        };
        let visibility = Visibility::new(ctx, "visibility_pcf9.wgsl", map.visibility_entries())?;
        let name = match variant {
            Variant::Wil78 => "wil78",
            Variant::End10 => "end10",
        };
        Ok(Self {
            plan: super::Plan::new(
                options,
                scene,
                name,
                &["depth (opaque, then translucent casters)"],
            ),
            variant,
            shadow_pass,
            map,
            opaque_pipeline,
            translucent,
            visibility,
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
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.shadow_pass.update(ctx, light, seed);
        let name = format!("{} depth", self.name());
        ctx.timed_pass(timer, &name, |encoder, ts| {
            let mut pass = begin_depth_pass(encoder, &self.map.layers[0], ts);
            draw_opaque(
                &mut pass,
                &self.opaque_pipeline,
                &self.shadow_pass,
                scene,
                scene.opaque(),
            );
            if let Some((pipelines, group)) = &self.translucent {
                if let Some(group) = group {
                    pass.set_bind_group(3, group, &[]);
                }
                pipelines.draw(&mut pass, &self.shadow_pass, scene, None);
            }
        })
    }

    fn visibility(&self) -> &Visibility {
        &self.visibility
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        Ok((
            self.map.size,
            self.map.size,
            depth_picture(&self.map.read(ctx, 0)?, None),
        ))
    }

    fn plan(&self) -> &super::Plan {
        &self.plan
    }
    fn depth_step(&self) -> f32 {
        super::FLOAT32_DEPTH_STEP
    }

    fn describe(&self) -> String {
        let what = match (self.variant, self.translucent.is_some()) {
            (Variant::Wil78, true) => "translucent casters rendered opaque where covered",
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
