//! Issue 8's statistical tests on every sample scene, against the exact reference (the CPU ray
//! cast of cssm::reference, independent of the kit's WGSL):
//! - unbiasedness, at the camera's lit shading points, within K_SIGMA standard errors of the
//!   mean over seeds: CSSM2 against the exact expectation of its 13-tap lookup (the reference at
//!   each tap's texel, reference/expected.rs), penumbrae included; CSSM2-MSAA, CSSM1 and End10
//!   (on monochrome versions, where its one decision for all channels is exact) where the
//!   reference is uniform over the lookup's footprint, so every expectation is its value (and
//!   there too CSSM2's variants: the paper's xi per channel, the bilinear filter);
//! - the deep shadow map (`deep`, deterministic) equals the reference where the reference is
//!   uniform over its footprint, and over the whole image it is unbiased and below CSSM2's error;
//! - the variance law: one CSSM2 lookup's spread over seeds is the binomial sqrt(p (1 - p) / 13)
//!   of 13 independent taps, and means over 8 seeds spread sqrt(8) times less.

mod common;

use common::*;
use cssm::gpu::scene::GpuScene;
use cssm::gpu::GpuContext;
use cssm::methods::{self, Cssm2Filter, MethodOptions, XiMode};
use cssm::receivers::probe::ProbePoint;
use cssm::receivers::shading_points::{self, ShadingPoints};
use cssm::reference::Reference;
use cssm::scene::Scene;
use cssm::studies::accuracy;
use glam::Vec3;

const SEEDS: u32 = 32;

/// Every 7th of the camera's lit shading points, with its normal (for the receiver-plane bias),
/// that faces the light within 60 degrees (grazing receivers are the stress sweep's subject).
fn shading_points(ctx: &GpuContext, scene: &Scene) -> Vec<ProbePoint> {
    let mut s = scene.clone();
    s.image_size = (192, 108);
    let gpu_scene = GpuScene::upload(ctx, &s).unwrap();
    let points = ShadingPoints::find(ctx, &s, &gpu_scene).unwrap();
    points
        .measured()
        .into_iter()
        .step_by(7)
        .filter(|&i| {
            let p = points.positions[i].unwrap();
            points.normals[i].dot(-scene.light_direction_at(p)) > 0.5
        })
        .map(|i| ProbePoint {
            position: points.positions[i].unwrap(),
            normal: Some(points.normals[i]),
        })
        .collect()
}

fn partial(v: Vec3) -> bool {
    v.min_element() < 0.98 && v.max_element() > 0.02
}

/// Up to `max` of `points`, partial values first, spread over the list.
fn pick(mut points: Vec<(ProbePoint, Vec3)>, max: usize) -> Vec<(ProbePoint, Vec3)> {
    points.sort_by_key(|(_, v)| !partial(*v));
    let partial_count = points.iter().filter(|(_, v)| partial(*v)).count();
    let (p, rest) = points.split_at(partial_count);
    let take = |v: &[(ProbePoint, Vec3)], n: usize| -> Vec<(ProbePoint, Vec3)> {
        let step = (v.len() / n.max(1)).max(1);
        v.iter().step_by(step).take(n).copied().collect()
    };
    let mut out = take(p, max * 3 / 4);
    out.extend(take(rest, max - out.len()));
    out
}

/// Up to `max` shading points where the reference is uniform over every lookup's footprint.
fn uniform_points(ctx: &GpuContext, scene: &Scene, max: usize) -> Vec<(ProbePoint, Vec3)> {
    let candidates = shading_points(ctx, scene);
    let reference = Reference::new(scene);
    let positions: Vec<Vec3> = candidates.iter().map(|c| c.position).collect();
    let uniform = uniform_reference_points(scene, &reference, &positions);
    let with_normals = uniform
        .into_iter()
        .map(|(p, v)| (*candidates.iter().find(|c| c.position == p).unwrap(), v))
        .collect();
    pick(with_normals, max)
}

/// CSSM2 against the exact expectation of its 13-tap lookup at any shading point (penumbrae
/// included); CSSM2-MSAA and CSSM1 where the reference is uniform (their filters differ).
fn check_scene(scene: &Scene, name: &str, min_expected_partial: usize, min_uniform_partial: usize) {
    let ctx = context();
    let reference = Reference::new(scene);
    // Points where a caster lies within the depth bias of the receiver (a bottle's base on the
    // ground) are ambiguous: which side of the bias its fragments fall on depends on rounding.
    // Kept: points whose expectation is the same for half and twice the bias.
    let expectation = |p: &ProbePoint, scale: f32| {
        reference.cssm2_expectation(
            scene,
            p.position,
            p.normal,
            scene.shadow_map_size,
            1.0,
            scale,
        )
    };
    let expected: Vec<(ProbePoint, Vec3)> = shading_points(&ctx, scene)
        .into_iter()
        .filter(|p| {
            (expectation(p, 0.5) - expectation(p, 2.0))
                .abs()
                .max_element()
                < 1e-4
        })
        .map(|p| (p, expectation(&p, 1.0)))
        .collect();
    let expected = pick(expected, 24);
    let partial_count = expected.iter().filter(|(_, v)| partial(*v)).count();
    assert!(
        partial_count >= min_expected_partial,
        "{name}: only {partial_count} shading points with a partial CSSM2 expectation"
    );
    eprintln!(
        "{name}: cssm2 at {} points, {partial_count} partial",
        expected.len()
    );
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let points: Vec<ProbePoint> = expected.iter().map(|(p, _)| *p).collect();
    let r = probe_points(&ctx, scene, "cssm2", &options, &points, SEEDS);
    for (i, (_, e)) in expected.iter().enumerate() {
        assert_expected_binomial(
            &r,
            i,
            *e,
            13.0,
            &format!("{name}, cssm2 (13-tap expectation)"),
        );
    }

    let uniform = uniform_points(&ctx, scene, 16);
    let uniform_partial = uniform.iter().filter(|(_, v)| partial(*v)).count();
    assert!(
        uniform_partial >= min_uniform_partial && uniform.len() >= 8,
        "{name}: {} uniform points, {uniform_partial} of them partial",
        uniform.len()
    );
    let positions: Vec<ProbePoint> = uniform.iter().map(|(p, _)| *p).collect();
    // CSSM2's variants too (docs/accuracy.md): the paper's independent xi per channel, and the
    // bilinear filter, whose 13 taps weight 4 texels each (13 is the binomial floor's count).
    let variants = [
        ("cssm2-msaa", 13.0, options.clone()),
        ("cssm1", 9.0, options.clone()),
        (
            "cssm2",
            13.0,
            MethodOptions {
                xi: XiMode::Independent,
                ..options.clone()
            },
        ),
        (
            "cssm2",
            13.0,
            MethodOptions {
                filter: Cssm2Filter::Bilinear,
                ..options.clone()
            },
        ),
        // Stratified taps spread less than independent ones; the binomial floor stays a bound.
        (
            "cssm2",
            13.0,
            MethodOptions {
                xi: XiMode::Stratified,
                ..options.clone()
            },
        ),
    ];
    for (algo, taps, variant) in variants {
        if !runnable(&ctx, algo) {
            continue;
        }
        let r = probe_points(&ctx, scene, algo, &variant, &positions, SEEDS);
        let what = format!("{name}, {algo} ({:?}, {:?})", variant.xi, variant.filter);
        for (i, (_, exact)) in uniform.iter().enumerate() {
            assert_expected_binomial(&r, i, *exact, taps, &what);
        }
    }
}

/// The deep shadow map against the reference: exact at points where the reference is uniform
/// over its 4-texel bilinear footprint (the only approximation is the map's resolution), and over the
/// camera's lit shading points unbiased with a small error (the filter's blur at shadow edges).
fn check_deep(scene: &Scene, name: &str) {
    let ctx = context();
    let uniform = uniform_points(&ctx, scene, 16);
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let positions: Vec<ProbePoint> = uniform.iter().map(|(p, _)| *p).collect();
    let r = probe_points(&ctx, scene, "deep", &options, &positions, 1);
    for (i, (p, exact)) in uniform.iter().enumerate() {
        // 2e-3: a product of f32 fractions against the reference's f32 ray cast (rounding only;
        // a missed or extra layer is off by 0.1 or more on every sample scene's materials).
        let error = (r.mean[i] - *exact).abs().max_element();
        assert!(
            error < 2e-3,
            "{name}, deep at {:?}: {}, the reference {exact}",
            p.position,
            r.mean[i]
        );
    }
    let mut small = scene.clone();
    small.image_size = (320, 180);
    let gpu_scene = GpuScene::upload(&ctx, &small).unwrap();
    let record = |algo: &str| {
        let method = methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
        // The opaque population, as this comparison was made (tests/translucent_receivers.rs
        // measures the translucent one).
        let points = ShadingPoints::find(&ctx, &small, &gpu_scene).unwrap();
        let reference = shading_points::reference_visibility(&Reference::new(&small), &points);
        let populations = accuracy::Populations {
            opaque: (points, reference),
            translucent: None,
        };
        accuracy::evaluate(&ctx, &small, &gpu_scene, method.as_ref(), &populations, 1).unwrap()
    };
    let (deep, cssm2) = (record("deep"), record("cssm2"));
    eprintln!(
        "{name}: deep RMSE {:.4} bias {:+.5} chroma {:.4}; cssm2 RMSE {:.4} chroma {:.4}",
        deep.rmse, deep.bias, deep.chroma_rmse, cssm2.rmse, cssm2.chroma_rmse
    );
    // The filter blurs edges symmetrically: a mean error far below its RMSE.
    assert!(deep.bias.abs() < 0.003, "{name}: deep is biased: {deep:?}");
    // The exact end of the family: well below CSSM2 (one seed, the same pixels) in total and in
    // hue error. Measured 0.38-0.69 of CSSM2's RMSE at 480x270 (results.md); 0.85 leaves room for
    // this test's smaller image without admitting a method that only matches CSSM2.
    assert!(
        deep.rmse < 0.85 * cssm2.rmse && deep.chroma_rmse < cssm2.chroma_rmse,
        "{name}: deep {deep:?} against cssm2 {cssm2:?}"
    );
}

/// The scene with every transmission replaced by its channel mean: End10's case.
fn monochrome(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    for m in &mut s.materials {
        m.transmission = Vec3::splat(m.transmission.element_sum() / 3.0);
        m.spectral_transmission = None;
    }
    s
}

fn check_end10(scene: &Scene, name: &str) {
    let ctx = context();
    let grey = monochrome(scene);
    let points = uniform_points(&ctx, &grey, 12);
    let positions: Vec<ProbePoint> = points.iter().map(|(p, _)| *p).collect();
    let options = MethodOptions {
        shadow_map_size: grey.shadow_map_size,
        ..Default::default()
    };
    let r = probe_points(&ctx, &grey, "end10", &options, &positions, SEEDS);
    for (i, (_, exact)) in points.iter().enumerate() {
        // End10's 9-tap bilinear PCF over one stochastic depth map.
        assert_expected_binomial(&r, i, *exact, 9.0, &format!("{name} in grey, end10"));
    }
}

#[test]
fn bottles_methods_are_unbiased() {
    let scene = load("scenes/bottles/bottles.toml");
    check_scene(&scene, "bottles", 8, 4);
    check_end10(&scene, "bottles");
    check_deep(&scene, "bottles");
}

#[test]
fn scarf_gel_methods_are_unbiased() {
    let scene = load("scenes/scarf_gel/scarf_gel.toml");
    check_scene(&scene, "scarf_gel", 8, 4);
    check_end10(&scene, "scarf_gel");
    check_deep(&scene, "scarf_gel");
}

#[test]
fn building_methods_are_unbiased() {
    let scene = load("scenes/building/building.toml");
    check_scene(&scene, "building", 8, 4);
    check_end10(&scene, "building");
    check_deep(&scene, "building");
}

#[test]
fn hall_methods_are_unbiased() {
    let scene = load("scenes/hall/hall.toml");
    check_scene(&scene, "hall", 4, 2);
    check_deep(&scene, "hall");
}

#[test]
fn smoke_pipes_methods_are_unbiased() {
    let scene = load("scenes/smoke_pipes/smoke_pipes.toml");
    check_scene(&scene, "smoke_pipes", 8, 0);
    check_deep(&scene, "smoke_pipes");
}

// The shared models: Sibenik's rose window is checked against the same expectation in
// tests/shared_models.rs. Not here: the Cornell box, whose curved and vertical receivers (the
// sphere, the walls) break the expectation's model of a receiver (the reference read on the
// plane of constant light depth through it, casters within the bias skipped), and the scrub
// pine, whose needles' coverage texture is minified in the shadow map: the shadow pass filters
// it over each texel's footprint (mipmaps) where the reference reads it at the texel's centre.

#[test]
fn cssm2_noise_follows_the_binomial_law_in_taps_and_seeds() {
    let ctx = context();
    let scene = load("scenes/bottles/bottles.toml");
    let points: Vec<(ProbePoint, Vec3)> = uniform_points(&ctx, &scene, 24)
        .into_iter()
        .filter(|(_, v)| v.min_element() > 0.05 && v.max_element() < 0.95)
        .collect();
    assert!(points.len() >= 4, "{} fully partial points", points.len());
    let positions: Vec<ProbePoint> = points.iter().map(|(p, _)| *p).collect();
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    // In taps: 64 single-seed lookups per point.
    let r = probe_points(&ctx, &scene, "cssm2", &options, &positions, 64);
    for (i, (_, exact)) in points.iter().enumerate() {
        assert_binomial_spread(&r, i, *exact, 13.0, "bottles, cssm2, one seed");
    }
    // In seeds: 8 means of 8 seeds each. Pooled over points and channels (7 degrees of freedom
    // each), the variance of the means against the binomial p (1 - p) / (13 x 8) has at least
    // 7 x 12 degrees of freedom: within a factor 1.6 either way fails a true law below 1e-4.
    let mut groups = Vec::new();
    for g in 0..8u32 {
        let mut s = scene.clone();
        s.seed = scene.seed.wrapping_add(1000 + 8 * g);
        groups.push(probe_points(&ctx, &s, "cssm2", &options, &positions, 8));
    }
    let (mut seen, mut model, mut n) = (0.0f64, 0.0f64, 0);
    for (i, (_, exact)) in points.iter().enumerate() {
        for c in 0..3 {
            let means: Vec<f64> = groups.iter().map(|g| g.mean[i][c] as f64).collect();
            let m = means.iter().sum::<f64>() / 8.0;
            seen += means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 7.0;
            let p = exact[c] as f64;
            model += p * (1.0 - p) / (13.0 * 8.0);
            n += 1;
        }
    }
    let ratio = seen / model;
    assert!(
        (1.0 / 1.6..=1.6).contains(&ratio),
        "variance of 8-seed means / binomial model = {ratio} over {n} channel-points"
    );
}
