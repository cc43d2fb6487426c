//! A method run under another name, the one shape of the planner's Williams path (any method
//! on a scene without translucent casters, with its own plan line) and of `--algo auto` (the
//! chosen method under the name `auto`, with its choice).

use anyhow::Result;

use super::plan::Plan;
use super::shadow_method::{Choice, MethodCore, ShadowMethod};
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};

pub struct Renamed {
    pub name: &'static str,
    pub inner: Box<dyn ShadowMethod>,
    /// How it came to run `inner`, for `describe`.
    pub why: String,
    /// Its own plan line; None: `inner`'s.
    pub plan: Option<Plan>,
    pub choice: Option<Choice>,
}

impl ShadowMethod for Renamed {
    fn core(&self) -> &MethodCore {
        self.inner.core()
    }
    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()> {
        self.inner.passes(ctx, scene, timer)
    }
    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)> {
        self.inner.shadow_map_picture(ctx)
    }
    fn describe(&self) -> String {
        format!("{} ({}: {})", self.name, self.why, self.inner.describe())
    }
    fn name(&self) -> &'static str {
        self.name
    }
    fn plan(&self) -> &Plan {
        self.plan.as_ref().unwrap_or_else(|| self.inner.plan())
    }
    fn depth_step(&self) -> f32 {
        self.inner.depth_step()
    }
    fn choice(&self) -> Option<&Choice> {
        self.choice.as_ref()
    }
}
