//! The shadow-method trait and the core every method shares: its name, the planner's decision,
//! the caster passes' group 0 (the light and the seed) and the visibility it hands to the
//! receivers. A method implements what differs (its passes, its picture, its description); the
//! rest comes from the core through the trait's provided methods.

use anyhow::Result;

use super::bias::{depth_bias_for_step, FLOAT32_DEPTH_STEP};
use super::casters::ShadowPass;
use super::options::MethodOptions;
use super::plan::Plan;
use super::visibility::Visibility;
use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::scene::light::ShadowLight;
use crate::scene::Scene;

/// What `--algo auto` chose and why (`auto::choose`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Choice {
    pub chosen: &'static str,
    pub reason: String,
}

/// What every method holds.
pub struct MethodCore {
    /// The `--algo` name.
    pub name: &'static str,
    pub plan: Plan,
    /// Group 0 of every caster pass.
    pub shadow_pass: ShadowPass,
    pub visibility: Visibility,
}

impl MethodCore {
    /// The core of method `name` running `passes` on `scene`.
    pub fn new(
        name: &'static str,
        options: &MethodOptions,
        scene: &GpuScene,
        passes: &[&str],
        shadow_pass: ShadowPass,
        visibility: Visibility,
    ) -> Self {
        Self {
            name,
            plan: Plan::new(options, scene, name, passes),
            shadow_pass,
            visibility,
        }
    }
}

/// A shadow method: generates its shadow data and is looked up through its visibility module.
pub trait ShadowMethod {
    /// Name, plan, caster group and visibility.
    fn core(&self) -> &MethodCore;
    /// Records the method's shadow-map passes (the caster group already holds this frame's
    /// light and seed), each timed into `timer`.
    fn passes(&self, ctx: &GpuContext, scene: &GpuScene, timer: &mut PassTimer) -> Result<()>;
    /// The shadow map as an image (Figure 2, right): width, height, RGBA8 sRGB.
    fn shadow_map_picture(&self, ctx: &GpuContext) -> Result<(u32, u32, Vec<u8>)>;
    /// One line about the resources, for reports (format, size, bytes per texel).
    fn describe(&self) -> String;

    /// The `--algo` name.
    fn name(&self) -> &'static str {
        self.core().name
    }
    /// Renders the shadow data for this light and seed.
    fn generate(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        light: &ShadowLight,
        seed: u32,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.core().shadow_pass.update(ctx, light, seed);
        self.passes(ctx, scene, timer)
    }
    /// `generate` for `scene`'s light and seed.
    fn generate_for(
        &self,
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        timer: &mut PassTimer,
    ) -> Result<()> {
        self.generate(ctx, gpu_scene, &scene.shadow_light(), scene.seed, timer)
    }
    /// The visibility module and its bound resources (valid after `generate`).
    fn visibility(&self) -> &Visibility {
        &self.core().visibility
    }
    /// What the planner decided for this scene.
    fn plan(&self) -> &Plan {
        &self.core().plan
    }
    /// What `--algo auto` chose, when this is its method.
    fn choice(&self) -> Option<&Choice> {
        None
    }
    /// The largest rounding of a stored depth in [0.5, 1] (light-depth units): what the constant
    /// depth bias must cover (`bias::default_depth_bias`). Depth32Float unless a method says.
    fn depth_step(&self) -> f32 {
        FLOAT32_DEPTH_STEP
    }
}

/// The constant depth bias a method gets unless the scene sets `[shadow] depth_bias`: two steps
/// of its stored depth (rounding on both sides of the compare), and at least 2^-16 for the f32
/// formats, whose receivers' depths differ from the rasteriser's by more than a step (a
/// different order of operations). Measured by `cssm stress` (docs/stability.md): one Rgba16Float
/// step is the least that shows no acne, a quarter of it self-shadows half the taps.
pub fn default_depth_bias(method: &dyn ShadowMethod) -> f32 {
    depth_bias_for_step(method.depth_step())
}
