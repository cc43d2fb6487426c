//! CSSM2 on the analytic board (scenes/analytic): every region has a closed-form visibility under
//! a white light straight down, and the kit's lookup (through the `probe` path, on the GPU) must
//! reproduce it in expectation over seeds (paper sec. 3.1 and Figure 1).

mod common;

use common::*;
use cssm::methods::MethodOptions;
use glam::Vec3;

const SEEDS: u32 = 64;
const GREEN: Vec3 = Vec3::new(0.1, 0.9, 0.1);
const MAGENTA: Vec3 = Vec3::new(0.8, 0.3, 0.9);

/// Five points per region, each at least 0.6 m (15 texels of the 512 map) inside it, so all 13
/// taps (reach 7 texels + 2 texels of jitter) fall in the region.
fn region(x0: f32, x1: f32, y: f32, z0: f32, z1: f32) -> Vec<Vec3> {
    let (xm, zm) = ((x0 + x1) / 2.0, (z0 + z1) / 2.0);
    vec![
        Vec3::new(xm, y, zm),
        Vec3::new(x0 + 0.6, y, z0 + 0.6),
        Vec3::new(x1 - 0.6, y, z0 + 0.6),
        Vec3::new(x0 + 0.6, y, z1 - 0.6),
        Vec3::new(x1 - 0.6, y, z1 - 0.6),
    ]
}

/// (what, points, expected visibility).
fn cases() -> Vec<(&'static str, Vec<Vec3>, Vec3)> {
    vec![
        (
            "floor under the green pane gets t (Figure 1b)",
            region(-9.0, -5.0, 0.0, -3.0, 3.0),
            GREEN,
        ),
        (
            "floor under both panes gets the product (Figure 1d)",
            region(-1.0, 1.0, 0.0, -3.0, 3.0),
            GREEN * MAGENTA,
        ),
        (
            "floor under the lower pane alone",
            region(-3.0, -1.0, 0.0, -3.0, 3.0),
            GREEN,
        ),
        (
            "floor under the upper pane alone",
            region(1.0, 3.0, 0.0, -3.0, 3.0),
            MAGENTA,
        ),
        (
            "floor under the screen: 1 - (1 - 0.5) * 0.25",
            region(5.0, 9.0, 0.0, -3.0, 3.0),
            Vec3::splat(0.875),
        ),
        (
            "floor under the opaque box is black",
            region(-2.0, 2.0, 0.0, 5.0, 9.0),
            Vec3::ZERO,
        ),
        (
            "open floor is lit",
            region(-8.0, 8.0, 0.0, -6.0, -4.0),
            Vec3::ONE,
        ),
        (
            "the pane's lit face is not shadowed by itself (Figure 1a)",
            region(-9.0, -5.0, 2.0, -3.0, 3.0),
            Vec3::ONE,
        ),
        (
            "the lower pane receives the upper pane's colour only",
            region(-1.0, 1.0, 2.0, -3.0, 3.0),
            MAGENTA,
        ),
        (
            "the upper pane is lit",
            region(-1.0, 3.0, 3.5, -3.0, 3.0),
            Vec3::ONE,
        ),
        (
            "the box's top is lit",
            region(-2.0, 2.0, 2.5, 5.0, 9.0),
            Vec3::ONE,
        ),
    ]
}

fn check(options: &MethodOptions, seeds: u32, check_spread: bool) {
    let ctx = context();
    let mut scene = load("scenes/analytic/analytic.toml");
    scene.shadow_map_size = options.shadow_map_size;
    let cases = cases();
    let points: Vec<Vec3> = cases.iter().flat_map(|(_, p, _)| p.clone()).collect();
    let result = probe_scene(&ctx, &scene, "cssm2", options, &points, seeds);
    let mut i = 0;
    for (what, pts, expected) in &cases {
        for _ in pts {
            assert_expected(&result, i, *expected, what);
            if check_spread {
                assert_binomial_spread(&result, i, *expected, 13.0, what);
            }
            i += 1;
        }
    }
}

#[test]
fn cssm2_rgba16float_matches_the_analytic_visibility() {
    check(
        &MethodOptions {
            shadow_map_size: 512,
            ..Default::default()
        },
        SEEDS,
        true,
    );
}

#[test]
fn probe_is_deterministic_for_a_seed_and_varies_across_seeds() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let options = MethodOptions {
        shadow_map_size: 512,
        ..Default::default()
    };
    let points = region(-9.0, -5.0, 0.0, -3.0, 3.0);
    let a = probe_scene(&ctx, &scene, "cssm2", &options, &points, 1);
    let b = probe_scene(&ctx, &scene, "cssm2", &options, &points, 1);
    assert_eq!(
        a.mean, b.mean,
        "same seed, same scene: bit-identical visibility"
    );
    let mut other = scene.clone();
    other.seed += 1000;
    let c = probe_scene(&ctx, &other, "cssm2", &options, &points, 1);
    assert_ne!(
        a.mean, c.mean,
        "a different seed must give a different stochastic map"
    );
}

#[test]
fn a_scene_without_opaque_casters_skips_the_depth_pass_and_still_shadows() {
    // Only the two stacked panes: no opaque caster, so CSSM2 clears instead of copying depth.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_opaque");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        repo().join("scenes/analytic/board.mtl"),
        dir.join("board.mtl"),
    )
    .unwrap();
    std::fs::write(
        dir.join("panes.obj"),
        "mtllib board.mtl\no lower\nusemtl green_glass\nv -3 2 -3\nv 1 2 -3\nv 1 2 3\nv -3 2 3\nf 4 3 2 1\n\
         o upper\nusemtl magenta_glass\nv -1 3.5 -3\nv 3 3.5 -3\nv 3 3.5 3\nv -1 3.5 3\nf 8 7 6 5\n",
    )
    .unwrap();
    let scene = cssm::scene::config::load(&dir.join("panes.obj")).unwrap();
    assert!(!scene.has_opaque());
    let ctx = context();
    let points = region(-1.0, 1.0, 2.0, -3.0, 3.0);
    let result = probe_scene(
        &ctx,
        &scene,
        "cssm2",
        &MethodOptions {
            shadow_map_size: 512,
            ..Default::default()
        },
        &points,
        SEEDS,
    );
    for i in 0..points.len() {
        assert_expected(
            &result,
            i,
            MAGENTA,
            "lower pane under the upper one, no opaque casters",
        );
    }
}

#[test]
fn a_bare_obj_gets_a_light_straight_down() {
    let scene = cssm::scene::config::load(&repo().join("scenes/analytic/board.obj")).unwrap();
    let ctx = context();
    let points = region(-9.0, -5.0, 0.0, -3.0, 3.0);
    let result = probe_scene(
        &ctx,
        &scene,
        "cssm2",
        &MethodOptions {
            shadow_map_size: 1024,
            ..Default::default()
        },
        &points,
        32,
    );
    for i in 0..points.len() {
        assert_expected(&result, i, GREEN, "bare OBJ, floor under the green pane");
    }
}
