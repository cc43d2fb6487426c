//! `--algo auto`: the method a scene needs, chosen by rules that read the scene, never the
//! clock, so the choice is the same for a scene and a budget on every run and device of the same
//! limits:
//! 1. no translucent caster in the light's frustum: Williams 78 (a depth map is exact there);
//! 2. else the deep shadow map when its fragments fit the memory budget and its lists are
//!    short: it is exact, and its lookup reads 4 texels' lists, about `LOOKUP_TAPS` / 4 nodes
//!    each before it reads more than CSSM2's 13 taps;
//! 3. else CSSM2: bounded memory (one colour target), no overflow, whatever the scene.

use crate::scene::caster_class::CasterClass;
use anyhow::Result;

use super::casters::ShadowPass;
use super::deep::Deep;
use super::options::MethodOptions;
use super::shadow_method::Choice;
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::scene::Scene;

/// The `--algo` value that chooses.
pub const AUTO: &str = "auto";

/// Texel reads of CSSM2's lookup: its 13 taps (eq. 2-3).
pub const LOOKUP_TAPS: f64 = 13.0;

/// The default memory budget of the deep map: half of what one storage binding may hold.
pub fn default_memory_budget(ctx: &GpuContext) -> u64 {
    ctx.device.limits().max_storage_buffer_binding_size / 2
}

/// The method for `scene` under `options` (`--memory-budget` in `options.memory_budget`).
pub fn choose(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Choice> {
    let light = scene.shadow_light();
    let frustum = ShadowPass::new(ctx);
    frustum.update(ctx, &light, scene.seed);
    let stochastic = gpu_scene
        .casters(CasterClass::Stochastic, true)
        .filter(|d| frustum.casts(d))
        .count();
    if stochastic == 0 && scene.particles.is_empty() {
        return Ok(Choice {
            chosen: super::pcf_depth::WIL78.name,
            reason: "no stochastic caster in the light's frustum (opaque and cut-out only): a depth map is exact".into(),
        });
    }
    let budget = options
        .memory_budget
        .unwrap_or_else(|| default_memory_budget(ctx));
    let size = options.shadow_map_size;
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    // Count the fragments with the least budget, then, where they fit, measure the lists.
    let counter = Deep::new(
        ctx,
        gpu_scene,
        &MethodOptions {
            deep_budget: Some(1),
            ..options.clone()
        },
    )?;
    let (fragments, _) = counter.count(ctx, gpu_scene, &light, scene.seed)?;
    let bytes = Deep::bytes_for(size, fragments);
    if bytes > budget {
        return Ok(Choice {
            chosen: "cssm2",
            reason: format!(
                "the deep map's {fragments} translucent fragments at {size}^2 need {:.1} MiB, over \
                 the {:.1} MiB memory budget: CSSM2's memory is bounded",
                mib(bytes),
                mib(budget)
            ),
        });
    }
    let lists = Deep::new(
        ctx,
        gpu_scene,
        &MethodOptions {
            deep_budget: Some(fragments.max(1)),
            ..options.clone()
        },
    )?;
    let (_, covered) = lists.count(ctx, gpu_scene, &light, scene.seed)?;
    let covered = covered.unwrap_or(0).max(1);
    let mean = fragments as f64 / covered as f64;
    let longest = LOOKUP_TAPS / 4.0;
    Ok(if mean <= longest {
        Choice {
            chosen: "deep",
            reason: format!(
                "exact: {fragments} translucent fragments fit in {:.1} MiB of the {:.1} MiB \
                 budget, {mean:.2} per covered texel (at most {longest:.2}: its 4-texel lookup \
                 reads no more than CSSM2's 13 taps)",
                mib(bytes),
                mib(budget)
            ),
        }
    } else {
        Choice {
            chosen: "cssm2",
            reason: format!(
                "the deep map's lists hold {mean:.2} fragments per covered texel (over \
                 {longest:.2}: its 4-texel lookup would read more than CSSM2's 13 taps)"
            ),
        }
    })
}
