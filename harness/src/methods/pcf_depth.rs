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
use super::options::MethodOptions;
use super::resources::PcfDepthMap;
use super::shadow_method::{MethodCore, ShadowMethod};
use super::visibility::Visibility;
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::casters::{CasterPass, CasterPipelines, ShadowPass, SHADOW_DEPTH_FORMAT};
use crate::methods::opaque_casters::OpaqueDepth;

/// The passes it runs, for the plan.
const PASSES: &[&str] = &["depth (opaque and cut-out, then stochastic casters)"];

/// One form of the single-depth-map method: how its translucent casters enter the map.
pub struct Form {
    /// The `--algo` name.
    pub name: &'static str,
    /// The translucent casters' pipeline, in wgpu errors.
    pub label: &'static str,
    /// The translucent casters' pass module and its fragment entry point.
    pub module: &'static str,
    pub entry: &'static str,
    /// Stochastic depth (binds `StochasticDepthPass` at group 3) rather than a cut-out test.
    pub stochastic: bool,
    /// What the map holds of translucent casters, for reports.
    pub about: &'static str,
}

/// Williams 1978: translucent casters are opaque wherever they have any coverage.
pub const WIL78: Form = Form {
    name: "wil78",
    label: "wil78 translucent as opaque",
    module: "shadow_depth_cutout.wgsl",
    entry: "fs_shadow_depth_cutout",
    stochastic: false,
    about: "translucent casters rendered opaque where covered",
};

/// Enderton et al. 2010: stochastic depth with rho = (1 - mean(t)) alpha.
pub const END10: Form = Form {
    name: "end10",
    label: "end10 stochastic depth",
    module: "stochastic_depth.wgsl",
    entry: "fs_stochastic_depth",
    stochastic: true,
    about: "stochastic translucent casters, t_mono = mean(t)",
};

pub struct PcfDepth {
    form: &'static Form,
    map: PcfDepthMap,
    opaque: OpaqueDepth,
    /// The translucent casters' depth pass (cut-out for Wil78, stochastic for End10) and its
    /// group 3; None when Wil78 ignores them.
    translucent: Option<(CasterPipelines, Option<wgpu::BindGroup>)>,
    core: MethodCore,
}

impl PcfDepth {
    pub fn new(
        ctx: &GpuContext,
        scene: &GpuScene,
        options: &MethodOptions,
        form: &'static Form,
    ) -> Result<Self> {
        let size = options.shadow_map_size;
        let shadow_pass = ShadowPass::for_options(ctx, options);
        let map = PcfDepthMap::new(ctx, "depth shadow map", size, 1)?;
        let opaque = OpaqueDepth::new(ctx, &shadow_pass, scene, options)?;
        let ignored = !form.stochastic && options.wil78_ignore_translucent;
        let translucent = if ignored {
            None
        } else {
            let stochastic = form.stochastic.then(|| {
                StochasticDepthPass {
                    transmission_weights: [1.0 / 3.0; 3],
                    stream: 0,
                }
                .group(ctx)
            });
            let pipelines = CasterPass {
                pass_layout: stochastic.as_ref().map(|(layout, _)| layout),
                ..CasterPass::depth(form.label, form.module, form.entry)
            }
            .build(ctx, &shadow_pass, scene)?;
            Some((pipelines, stochastic.map(|(_, group)| group)))
        };
        let visibility = Visibility::new(ctx, "visibility_pcf9.wgsl", map.visibility_resources())?;
        Ok(Self {
            form,
            map,
            opaque,
            translucent,
            core: MethodCore::new(form.name, options, scene, PASSES, shadow_pass, visibility),
        })
    }

    /// The depth map the passes draw (for passes besides the lookup: the temporal history's
    /// shadow motion, receivers/shadow_motion.rs).
    pub fn map(&self) -> &PcfDepthMap {
        &self.map
    }
}

impl ShadowMethod for PcfDepth {
    fn core(&self) -> &MethodCore {
        &self.core
    }

    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        let name = format!("{} depth", self.name());
        ctx.timed_pass(timer, &name, |encoder, ts| {
            let mut pass = self.opaque.begin(
                encoder,
                &self.map.layers[0],
                ts,
                &self.core.shadow_pass,
                scene,
            );
            if let Some((pipelines, group)) = &self.translucent {
                if let Some(group) = group {
                    pass.set_bind_group(3, group, &[]);
                }
                pipelines.draw(&mut pass, &self.core.shadow_pass, scene, None);
            }
        })
    }

    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        Ok(self.map.picture(&self.map.read(ctx, 0)?, None))
    }

    fn describe(&self) -> String {
        let what = if self.translucent.is_some() {
            self.form.about
        } else {
            "translucent casters ignored"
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
