//! CSSM2 on the analytic board (scenes/analytic): every region has a closed-form visibility under
//! a white light straight down, and the kit's lookup (through the `probe` path, on the GPU) must
//! reproduce it in expectation over seeds (paper sec. 3.1 and Figure 1).

mod common;

use common::board::{all_points, region, Region, GREEN, MAGENTA};
use common::*;
use cssm::methods::MethodOptions;

const SEEDS: u32 = 64;

fn options() -> MethodOptions {
    MethodOptions {
        shadow_map_size: 512,
        ..Default::default()
    }
}

#[test]
fn cssm2_rgba16float_matches_the_analytic_visibility() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let result = probe_scene(&ctx, &scene, "cssm2", &options(), &points, SEEDS);
    for (i, r) in regions.iter().enumerate() {
        assert_expected(&result, i, r.exact(), r.describe());
        // 13 independent single-texel taps per lookup (eq. 2-3).
        assert_binomial_spread(&result, i, r.exact(), 13.0, r.describe());
    }
}

#[test]
fn probe_is_deterministic_for_a_seed_and_varies_across_seeds() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let points = Region::FloorUnderGreen.points();
    let a = probe_scene(&ctx, &scene, "cssm2", &options(), &points, 1);
    let b = probe_scene(&ctx, &scene, "cssm2", &options(), &points, 1);
    assert_eq!(
        a.mean, b.mean,
        "same seed, same scene: bit-identical visibility"
    );
    let mut other = scene.clone();
    other.seed += 1000;
    let c = probe_scene(&ctx, &other, "cssm2", &options(), &points, 1);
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
    for algo in ["cssm2", "cssm2-msaa"]
        .into_iter()
        .filter(|a| runnable(&ctx, a))
    {
        let result = probe_scene(&ctx, &scene, algo, &options(), &points, SEEDS);
        for i in 0..points.len() {
            assert_expected(
                &result,
                i,
                MAGENTA,
                &format!("{algo}: lower pane under the upper one, no opaque casters"),
            );
        }
    }
}

#[test]
fn a_bare_obj_gets_a_light_straight_down() {
    let scene = cssm::scene::config::load(&repo().join("scenes/analytic/board.obj")).unwrap();
    let ctx = context();
    let points = Region::FloorUnderGreen.points();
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

#[test]
fn a_spot_light_projects_the_same_colours() {
    // A spot 12 m above the board's centre: perspective shadow map, depth z / w. A floor point p
    // lies in the shadow of a pane at height h where the pane's point q = p (12 - h) / 12 (the
    // light is at x = z = 0), so the pane regions' points scaled by 12 / 10 are on the floor below
    // the panes at h = 2 (and, for the stacked pair, below the upper pane at 3.5 too).
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("spot");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("spot.toml"),
        format!(
            "obj = {:?}\nseed = 1\nshadow_map_size = 1024\n[light]\ntype = \"spot\"\nposition = [0.0, 12.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncone_angle_deg = 100\n",
            repo().join("scenes/analytic/board.obj").canonicalize().unwrap()
        ),
    )
    .unwrap();
    let scene = cssm::scene::config::load(&dir.join("spot.toml")).unwrap();
    let up = Some(glam::Vec3::Y);
    let floor_below = |pane: Vec<glam::Vec3>| {
        pane.into_iter()
            .map(|q| glam::Vec3::new(q.x * 1.2, 0.0, q.z * 1.2))
    };
    let cases: Vec<(&str, Vec<glam::Vec3>, glam::Vec3)> = vec![
        (
            "floor below the green pane",
            floor_below(region(-9.0, -5.0, 2.0, -3.0, 3.0)).collect(),
            GREEN,
        ),
        (
            "floor below both panes",
            floor_below(region(-1.0, 1.0, 2.0, -3.0, 3.0)).collect(),
            GREEN * MAGENTA,
        ),
        (
            "floor below the screen",
            floor_below(region(5.0, 8.0, 2.0, -3.0, 3.0)).collect(),
            glam::Vec3::splat(0.875),
        ),
        (
            "the green pane's lit face",
            region(-9.0, -5.0, 2.0, -3.0, 3.0),
            glam::Vec3::ONE,
        ),
    ];
    let points: Vec<cssm::receivers::probe::ProbePoint> = cases
        .iter()
        .flat_map(|(_, pts, _)| {
            pts.iter()
                .map(|&position| cssm::receivers::probe::ProbePoint {
                    position,
                    normal: up,
                })
        })
        .collect();
    let ctx = context();
    for algo in ["cssm2", "cssm1"] {
        let result = probe_points(&ctx, &scene, algo, &options(), &points, SEEDS);
        let mut i = 0;
        for (what, pts, expected) in &cases {
            for _ in pts {
                assert_expected(
                    &result,
                    i,
                    *expected,
                    &format!("{algo}, spot light: {what}"),
                );
                i += 1;
            }
        }
    }
}
