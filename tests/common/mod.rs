//! Shared helpers of the GPU tests: open the adapter, load a scene, probe it, and assert
//! stochastic results with bounds from the spread over seeds.
#![allow(dead_code)]

pub mod board;

use std::path::PathBuf;

use cssm::gpu::scene::GpuScene;
use cssm::gpu::GpuContext;
use cssm::methods::{self, MethodOptions};
use cssm::receivers::probe::{self, ProbeOptions, ProbeResult};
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
        cssm::testing::note(&format!(
            "{algo} on {} (wgpu's GL backend cannot run it)",
            ctx.adapter_summary()
        ));
    }
    ok
}

pub fn load(rel: &str) -> Scene {
    scene::config::load(&repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e:#}"))
}

/// Material `name` of `scene`.
pub fn material<'a>(scene: &'a Scene, name: &str) -> &'a cssm::scene::Material {
    scene
        .materials
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no material {name}"))
}

/// The caster class the plan gives material `name` of `scene`.
pub fn material_class(scene: &Scene, name: &str) -> cssm::scene::caster_class::CasterClass {
    material(scene, name).caster_class()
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

/// `assert_expected` with the standard error never below the binomial model's: each of `taps`
/// independent taps per seed passes with probability `expected`, so the mean over n seeds has
/// standard error sqrt(p (1 - p) / (taps n)). For rare events (p = 0.002: no lit tap in 24 x 13
/// is likely) the sample spread is 0 and would demand an exact match; the model's does not.
pub fn assert_expected_binomial(
    result: &ProbeResult,
    i: usize,
    expected: Vec3,
    taps: f32,
    what: &str,
) {
    let mean = result.mean[i];
    let se = result.std_error(i);
    for c in 0..3 {
        let p = expected[c].clamp(0.0, 1.0);
        let model = (p * (1.0 - p) / (taps * result.seeds as f32)).sqrt();
        let bound = K_SIGMA * se[c].max(model) + DETERMINISTIC_EPS;
        assert!(
            (mean[c] - expected[c]).abs() <= bound,
            "{what}: point {:?} channel {c}: mean {} over {} seeds, expected {}, |diff| {} > bound {bound}",
            result.points[i],
            mean[c],
            result.seeds,
            expected[c],
            (mean[c] - expected[c]).abs(),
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

/// Where the exact reference is the same over the whole lookup footprint: the 13-tap filter
/// reaches 7 texels plus 2 of jitter (eq. 3-4), the 9-tap PCF 2 plus bilinear, so points whose
/// reference value is constant within 10 texels are points where every method's expectation is
/// that value. Returns (point, reference value) for the candidates that qualify.
pub fn uniform_reference_points(
    scene: &Scene,
    reference: &cssm::reference::Reference,
    candidates: &[Vec3],
) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for &p in candidates {
        let reach = 10.0 * scene.texel_world_size(p);
        let centre = reference.visibility(p);
        let uniform = (0..16).all(|k| {
            let a = k as f32 * std::f32::consts::TAU / 16.0;
            let r = if k % 2 == 0 { reach } else { reach * 0.5 };
            let q = p + Vec3::new(a.cos() * r, 0.0, a.sin() * r);
            (reference.visibility(q) - centre).abs().max_element() < 1e-3
        });
        if uniform {
            out.push((p, centre));
        }
    }
    out
}

/// A grid of `n` x `n` points at height y over [x0, x1] x [z0, z1].
pub fn grid(x0: f32, x1: f32, y: f32, z0: f32, z1: f32, n: usize) -> Vec<Vec3> {
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let fx = (i as f32 + 0.5) / n as f32;
            let fz = (j as f32 + 0.5) / n as f32;
            out.push(Vec3::new(x0 + (x1 - x0) * fx, y, z0 + (z1 - z0) * fz));
        }
    }
    out
}

/// Probes points on upward-facing surfaces (normal +y, for the receiver-plane bias).
pub fn probe_up(
    ctx: &GpuContext,
    scene: &Scene,
    algo: &str,
    points: &[Vec3],
    seeds: u32,
) -> ProbeResult {
    let points: Vec<probe::ProbePoint> = points
        .iter()
        .map(|&position| probe::ProbePoint {
            position,
            normal: Some(Vec3::Y),
        })
        .collect();
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    probe_points(ctx, scene, algo, &options, &points, seeds)
}

/// The shared models folder beside the repository (../shared/scenes), or None after
/// `cssm::testing::skip`: machines without it skip the tests of real models (CI fails).
pub fn shared_scenes() -> Option<PathBuf> {
    let dir = repo().join("../shared/scenes");
    if dir.join("sibenik/sibenik.obj").is_file() {
        Some(dir)
    } else {
        cssm::testing::skip(&format!(
            "the shared models folder {} is not there",
            dir.display()
        ));
        None
    }
}
