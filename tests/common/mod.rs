//! Shared helpers of the GPU tests: open the adapter, load a scene, probe it, and assert
//! stochastic results with bounds from the spread over seeds.
#![allow(dead_code)]

pub mod board;

use std::path::PathBuf;

use cssm::gpu::GpuContext;
use cssm::gpu_scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::probe::{self, ProbeOptions, ProbeResult};
use cssm::scene::{self, Scene};
use glam::Vec3;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn context() -> GpuContext {
    let ctx = GpuContext::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)");
    // CI installs lavapipe, so every test runs there; the GL fallback is for machines without root.
    if std::env::var_os("CI").is_some() {
        assert_eq!(
            ctx.info.backend,
            wgpu::Backend::Vulkan,
            "CI must run on Vulkan: {}",
            ctx.adapter_summary()
        );
    }
    ctx
}

/// Methods the adapter can run: wgpu's GL backend cannot run `@builtin(sample_mask)` outputs
/// (gfx-rs/wgpu issue 6085), so CSSM2-MSAA is left out there, with a note on stderr.
pub fn runnable(ctx: &GpuContext, algo: &str) -> bool {
    let ok = !(algo == "cssm2-msaa" && ctx.info.backend == wgpu::Backend::Gl);
    if !ok {
        eprintln!(
            "SKIPPED: {algo} on {} (wgpu's GL backend cannot run it)",
            ctx.adapter_summary()
        );
    }
    ok
}

pub fn load(rel: &str) -> Scene {
    scene::config::load(&repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e:#}"))
}

/// Probes `points` (no normals: receivers facing the light) in `scene` with `algo` over `seeds`.
pub fn probe_scene(
    ctx: &GpuContext,
    scene: &Scene,
    algo: &str,
    options: &MethodOptions,
    points: &[Vec3],
    seeds: u32,
) -> ProbeResult {
    let points: Vec<probe::ProbePoint> = points.iter().map(|&p| p.into()).collect();
    probe_points(ctx, scene, algo, options, &points, seeds)
}

/// Probes receiver points (with normals where given) in `scene` with `algo` over `seeds` seeds.
pub fn probe_points(
    ctx: &GpuContext,
    scene: &Scene,
    algo: &str,
    options: &MethodOptions,
    points: &[probe::ProbePoint],
    seeds: u32,
) -> ProbeResult {
    let gpu_scene = GpuScene::upload(ctx, scene).expect("upload");
    let method = methods::create(algo, ctx, &gpu_scene, options).expect("method");
    probe::probe(
        ctx,
        scene,
        &gpu_scene,
        method.as_ref(),
        points,
        &ProbeOptions {
            seeds,
            ..Default::default()
        },
    )
    .expect("probe")
}

/// How many standard errors a stochastic mean may sit from its expectation. With about 100
/// channel checks per run, 5 standard errors keep the chance of a false failure of a correct
/// implementation below 1e-4 (normal tail 5.7e-7 per check), while a wrong formula (e.g. rho = t
/// * alpha) misses by tens of standard errors.
pub const K_SIGMA: f32 = 5.0;

/// Floor of the bound for channels with no spread at all (exactly 0 or 1): what an f16 shadow
/// map and f32 averaging can lose, far below any modelling error.
pub const DETERMINISTIC_EPS: f32 = 1e-5;

/// Asserts |mean - expected| <= K_SIGMA * standard error (+ DETERMINISTIC_EPS) per channel.
pub fn assert_expected(result: &ProbeResult, i: usize, expected: Vec3, what: &str) {
    let mean = result.mean[i];
    let se = result.std_error(i);
    for c in 0..3 {
        let bound = K_SIGMA * se[c] + DETERMINISTIC_EPS;
        assert!(
            (mean[c] - expected[c]).abs() <= bound,
            "{what}: point {:?} channel {c}: mean {} over {} seeds, expected {}, |diff| {} > bound {bound} ({K_SIGMA} x standard error {})",
            result.points[i],
            mean[c],
            result.seeds,
            expected[c],
            (mean[c] - expected[c]).abs(),
            se[c]
        );
    }
}

/// Asserts that the spread over seeds matches independent taps: each of the n taps passes with
/// probability p = expected, so one seed's value has standard deviation sqrt(p (1 - p) / n).
/// The sample standard deviation over 64 seeds is within +-30% of the truth with probability
/// above 0.999 (chi-square, 63 degrees of freedom), so a factor of 1.5 either way is a safe bound; a
/// hash that correlated the taps or the seeds would exceed it.
pub fn assert_binomial_spread(
    result: &ProbeResult,
    i: usize,
    expected: Vec3,
    taps: f32,
    what: &str,
) {
    for c in 0..3 {
        let p = expected[c];
        let model = (p * (1.0 - p) / taps).sqrt();
        if model < 1e-3 {
            continue;
        }
        let seen = result.std_dev[i][c];
        assert!(
            seen <= 1.5 * model && seen >= model / 1.5,
            "{what}: point {:?} channel {c}: std over seeds {seen}, independent-tap model {model}",
            result.points[i]
        );
    }
}

/// Asserts a deterministic result within `tol` per channel (for methods without noise).
pub fn assert_within(result: &ProbeResult, i: usize, expected: Vec3, tol: f32, what: &str) {
    let mean = result.mean[i];
    for c in 0..3 {
        assert!(
            (mean[c] - expected[c]).abs() <= tol,
            "{what}: point {:?} channel {c}: {} expected {} (tolerance {tol})",
            result.points[i],
            mean[c],
            expected[c]
        );
    }
}

/// Asserts two stochastic estimates agree in expectation: |a - b| <= K_SIGMA * sqrt(se_a^2 +
/// se_b^2) (+ DETERMINISTIC_EPS) per channel; the seeds of the two runs are independent draws.
pub fn assert_agree(a: &ProbeResult, b: &ProbeResult, i: usize, what: &str) {
    let (sa, sb) = (a.std_error(i), b.std_error(i));
    for c in 0..3 {
        let bound = K_SIGMA * (sa[c] * sa[c] + sb[c] * sb[c]).sqrt() + DETERMINISTIC_EPS;
        let d = (a.mean[i][c] - b.mean[i][c]).abs();
        assert!(
            d <= bound,
            "{what}: point {:?} channel {c}: {} vs {} differ by {d} > bound {bound}",
            a.points[i],
            a.mean[i][c],
            b.mean[i][c]
        );
    }
}
