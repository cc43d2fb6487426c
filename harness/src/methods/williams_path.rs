//! The planner's Williams path: a scene without translucent casters needs no stochastic map,
//! so any method runs as a Williams shadow map under its own name.

use anyhow::Result;

use super::plan::Plan;
use super::shadow_method::{MethodCore, ShadowMethod};
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};

/// A method whose scene lets the planner replace it by another: a scene without translucent
/// casters needs no stochastic map, so every method reduces to a Williams shadow map, filtered
/// by hardware PCF (the 13-tap filter only averages stochastic noise, which such a map has none
/// of). It keeps its own name in reports.
struct Planned {
    name: &'static str,
    inner: Box<dyn ShadowMethod>,
    plan: Plan,
}

impl ShadowMethod for Planned {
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
        format!(
            "{} (the Williams path: {})",
            self.name,
            self.inner.describe()
        )
    }
    fn name(&self) -> &'static str {
        self.name
    }
    fn plan(&self) -> &Plan {
        &self.plan
    }
    fn depth_step(&self) -> f32 {
        self.inner.depth_step()
    }
}

/// `inner` (the Williams method) under `name`: what the planner runs for a method on a scene
/// without translucent casters.
pub fn planned(name: &'static str, inner: Box<dyn ShadowMethod>) -> Result<Box<dyn ShadowMethod>> {
    Ok(Box::new(Planned {
        name,
        inner,
        plan: Plan {
            enabled: true,
            summary: format!(
                "{name}: no translucent casters: the Williams path (one depth pass, 9-tap hardware PCF); casters outside the light's frustum culled"
            ),
        },
    }))
}
