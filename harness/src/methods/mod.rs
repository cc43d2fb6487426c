//! Shadow methods. Each renders its shadow data from the shared `GpuScene` through the caster
//! passes (`casters`) and exposes its kit visibility module (`visibility_*.wgsl`) with the bind
//! group it reads at the receivers' shadow group, so every receiver (lit surfaces, particles, fog
//! planes, probes) takes every method without a file per pair. `METHODS` is the one table of
//! methods: the CLI (names, help), `compare`, `stress` and the tests read it. Adding a method is
//! its file, its WGSL and one row.

pub mod auto;
pub mod bias;
pub mod casters;
pub mod cssm1;
pub mod cssm2;
pub mod deep;
pub mod opaque_casters;
pub mod options;
pub mod pcf_depth;
pub mod plan;
pub mod renamed;
pub mod resources;
pub mod shadow_method;
pub mod tinted;
pub mod visibility;
pub mod williams_path;

use anyhow::{bail, Result};

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;

pub use bias::{depth_bias_for_step, FLOAT32_DEPTH_STEP};
pub use options::{
    ColorFormat, Cssm2Copy, Cssm2Filter, CutoutTest, JitterReading, MethodOptions, XiMode,
};
pub use plan::Plan;
pub use resources::{depth_picture, linear_sampler, shadow_texture, PcfDepthMap};
pub use shadow_method::{default_depth_bias, MethodCore, ShadowMethod};
pub use visibility::{reflected_group, Visibility, RECEIVER_STAGES, SHADOW_GROUP};

/// The method the planner falls back to on scenes without translucent casters.
pub const WILLIAMS: &str = pcf_depth::WIL78.name;

/// One row of the method table.
pub struct MethodSpec {
    /// The `--algo` name.
    pub name: &'static str,
    /// Who and what, for picture labels and `--help`.
    pub label: &'static str,
    /// Its expectation is the exact coloured visibility (`cssm stress` checks stacked sheets
    /// against the reference for these, and only acne and leaks for the others).
    pub unbiased: bool,
    /// One of the few methods `cssm stress --quick` sweeps.
    pub quick: bool,
    /// How far its lookup's taps reach from the receiver under these options, in texels of a
    /// map of `--shadow-map-size`: the unit of a shadow's motion for the temporal history
    /// (wgsl/shadow_motion.wgsl).
    pub filter_radius_texels: fn(&MethodOptions) -> f32,
    pub create: fn(&GpuContext, &GpuScene, &MethodOptions) -> Result<Box<dyn ShadowMethod>>,
}

/// Every method, in the order `compare` shows them.
pub const METHODS: &[MethodSpec] = &[
    MethodSpec {
        name: "cssm2",
        label: "CSSM2 (McGuire & Enderton 2011)",
        unbiased: true,
        quick: true,
        filter_radius_texels: |o| 7.0 * o.tap_scale,
        create: |c, s, o| boxed(cssm2::Cssm2::new(c, s, o, &cssm2::FULL)),
    },
    MethodSpec {
        name: "cssm1",
        label: "CSSM1: one map per wavelength",
        unbiased: true,
        quick: true,
        filter_radius_texels: |_| 2.0,
        create: |c, s, o| boxed(cssm1::Cssm1::new(c, s, o)),
    },
    MethodSpec {
        name: WILLIAMS,
        label: "Williams 1978: glass is opaque",
        unbiased: false,
        quick: true,
        filter_radius_texels: |_| 2.0,
        create: |c, s, o| boxed(pcf_depth::PcfDepth::new(c, s, o, &pcf_depth::WIL78)),
    },
    MethodSpec {
        name: "end10",
        label: "Enderton 2010: no colour",
        unbiased: false,
        quick: false,
        filter_radius_texels: |_| 2.0,
        create: |c, s, o| boxed(pcf_depth::PcfDepth::new(c, s, o, &pcf_depth::END10)),
    },
    MethodSpec {
        name: "gos04",
        label: "Gosselin 2004: colour regardless of depth",
        unbiased: false,
        quick: false,
        filter_radius_texels: |_| 2.0,
        create: |c, s, o| boxed(tinted::Tinted::new(c, s, o, &tinted::GOS04)),
    },
    MethodSpec {
        name: "fil09",
        label: "StarCraft II (Filion 2008)",
        unbiased: false,
        quick: false,
        filter_radius_texels: |_| 2.0,
        create: |c, s, o| boxed(tinted::Tinted::new(c, s, o, &tinted::FIL09)),
    },
    MethodSpec {
        name: "cssm2-msaa",
        label: "CSSM2, 4x MSAA at half resolution",
        unbiased: true,
        quick: false,
        filter_radius_texels: |o| 7.0 * o.tap_scale,
        create: |c, s, o| boxed(cssm2::Cssm2::new(c, s, o, &cssm2::MSAA)),
    },
    MethodSpec {
        name: "deep",
        label: "Deep shadow map (Lokovic & Veach 2000): exact",
        unbiased: true,
        quick: false,
        filter_radius_texels: |_| 1.0,
        create: |c, s, o| boxed(deep::Deep::new(c, s, o)),
    },
];

/// `create`, and for `auto` (`auto::AUTO`) the method `auto::choose` picks for `scene`, under
/// the name `auto` with its choice.
pub fn create_for(
    algo: &str,
    ctx: &GpuContext,
    scene: &crate::scene::Scene,
    gpu_scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Box<dyn ShadowMethod>> {
    if algo != auto::AUTO {
        return create(algo, ctx, gpu_scene, options);
    }
    let choice = auto::choose(ctx, scene, gpu_scene, options)?;
    Ok(Box::new(renamed::Renamed {
        name: auto::AUTO,
        inner: create(choice.chosen, ctx, gpu_scene, options)?,
        why: format!("chose {}: {}", choice.chosen, choice.reason),
        plan: None,
        choice: Some(choice),
    }))
}

/// The filter radius of `method`'s lookup in texels of a map of `options.shadow_map_size`:
/// the table's for what it runs (the Williams path's PCF for a planned method, the chosen
/// method for `auto`).
pub fn filter_radius_texels(method: &dyn ShadowMethod, options: &MethodOptions) -> Result<f32> {
    Ok((spec(method.core().name)?.filter_radius_texels)(options))
}

/// A method's constructor as the table's `create` returns it.
fn boxed<M: ShadowMethod + 'static>(method: Result<M>) -> Result<Box<dyn ShadowMethod>> {
    Ok(Box::new(method?))
}

/// The names `--algo` accepts.
pub fn names() -> Vec<&'static str> {
    METHODS.iter().map(|m| m.name).collect()
}

pub fn spec(name: &str) -> Result<&'static MethodSpec> {
    METHODS.iter().find(|m| m.name == name).ok_or_else(|| {
        anyhow::anyhow!("unknown method {name:?}; available: {}", names().join(", "))
    })
}

/// Creates method `algo` for `scene`, or, where the planner finds the scene needs less (no
/// translucent casters), the Williams path under its name (`williams_path::planned`).
pub fn create(
    algo: &str,
    ctx: &GpuContext,
    scene: &GpuScene,
    options: &MethodOptions,
) -> Result<Box<dyn ShadowMethod>> {
    let row = spec(algo)?;
    check_map_size(ctx, algo, options.shadow_map_size)?;
    if options.plan && !scene.has_stochastic() && algo != WILLIAMS {
        return williams_path::planned(row.name, (spec(WILLIAMS)?.create)(ctx, scene, options)?);
    }
    (row.create)(ctx, scene, options)
}

fn check_map_size(ctx: &GpuContext, algo: &str, size: u32) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    if size == 0 || size > max {
        bail!("{algo}: shadow map size {size} is outside 1..={max} (this device's max_texture_dimension_2d)");
    }
    Ok(())
}
