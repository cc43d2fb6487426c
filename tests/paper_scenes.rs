//! The paper's scenes (scenes/, from `cssm generate`), checked by numbers: CSSM2 against the
//! independent CPU ray cast (cssm::reference) where the reference is uniform over the lookup's
//! footprint, plus each figure's claim in closed form. The committed scene files must equal what
//! the generators write today.

mod common;

use common::*;
use cssm::generate::{bottles, building, scarf_gel};
use cssm::reference::Reference;
use glam::Vec3;

const SEEDS: u32 = 24;

#[test]
fn committed_scenes_are_what_the_generators_write() {
    for g in cssm::generate::GENERATORS.iter().filter(|g| g.committed) {
        let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("generated")
            .join(g.name);
        cssm::generate::generate(g.name, &tmp).unwrap();
        let committed = repo().join("scenes").join(g.name);
        let mut files: Vec<_> = std::fs::read_dir(&tmp)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        files.sort();
        for f in files {
            let fresh = std::fs::read(tmp.join(&f)).unwrap();
            let old = std::fs::read(committed.join(&f)).unwrap_or_else(|_| {
                panic!(
                    "scenes/{}/{f:?} is missing: run `cssm generate {}`",
                    g.name, g.name
                )
            });
            assert!(
                fresh == old,
                "scenes/{}/{f:?} differs from the generator's output: run `cssm generate {}`",
                g.name,
                g.name
            );
        }
    }
}

/// CSSM2 at every candidate point where the reference is uniform, and the reference values seen.
fn cssm2_against_reference(
    scene: &cssm::scene::Scene,
    candidates: &[Vec3],
    what: &str,
) -> Vec<Vec3> {
    let reference = Reference::new(scene);
    let uniform = uniform_reference_points(scene, &reference, candidates);
    assert!(
        uniform.len() >= candidates.len() / 4,
        "{what}: only {} of {} points are uniform",
        uniform.len(),
        candidates.len()
    );
    let points: Vec<Vec3> = uniform.iter().map(|(p, _)| *p).collect();
    let ctx = context();
    let r = probe_up(&ctx, scene, "cssm2", &points, SEEDS);
    for (i, (_, exact)) in uniform.iter().enumerate() {
        // CSSM2's 13 single-texel taps.
        assert_expected_binomial(&r, i, *exact, 13.0, what);
    }
    uniform.iter().map(|(_, v)| *v).collect()
}

fn t(rgb: [f32; 3]) -> Vec3 {
    Vec3::from(rgb)
}

#[test]
fn figure_1_overlapping_bottle_shadows_are_products_and_lit_glass_is_unshadowed() {
    let scene = load("scenes/bottles/bottles.toml");
    // The table beyond the bottles, where their shadows fall and cross; not under a bottle's own
    // base, where its wall meets the table within the depth bias (contact shadows are the
    // stress sweep's business, not Figure 1's).
    let candidates: Vec<Vec3> = grid(-0.45, 0.45, 0.0, -0.3, 0.35, 28)
        .into_iter()
        .filter(|p| {
            bottles::BOTTLES
                .iter()
                .all(|(_, _, base)| (*p - Vec3::from(*base)).length() > 0.09)
        })
        .collect();
    let seen = cssm2_against_reference(&scene, &candidates, "bottles: table");
    // Each bottle casts two walls of its glass; the claims of Figure 1 (b) and (d).
    let [g, a, b] = bottles::BOTTLES.map(|(_, rgb, _)| t(rgb));
    let near = |v: Vec3, want: Vec3| (v - want).abs().max_element() < 1e-3;
    for (want, what) in [
        (g * g, "one green bottle"),
        (a * a, "one amber bottle"),
        (b * b, "one blue bottle"),
        (Vec3::ONE, "open table"),
        (Vec3::ZERO, "the label (opaque)"),
    ] {
        assert!(
            seen.iter().any(|&v| near(v, want)),
            "no uniform region shows {what} ({want})"
        );
    }
    let overlaps = [g * g * a * a, a * a * b * b, g * g * b * b];
    assert!(
        seen.iter().any(|&v| overlaps.iter().any(|&o| near(v, o))),
        "no uniform region where two bottles' shadows overlap; seen {seen:?}"
    );
    // Figure 1a: the lit side of each bottle receives the full light.
    let ctx = context();
    let light_from = -Vec3::new(0.74, -0.643, 0.198).normalize();
    let lit: Vec<cssm::receivers::probe::ProbePoint> = bottles::BOTTLES
        .iter()
        .map(|(_, _, base)| {
            let side = Vec3::new(light_from.x, 0.0, light_from.z).normalize();
            cssm::receivers::probe::ProbePoint {
                position: Vec3::from(*base) + side * 0.062 + Vec3::Y * 0.17,
                normal: Some(side),
            }
        })
        .collect();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let r = probe_points(&ctx, &scene, "cssm2", &options, &lit, SEEDS);
    for i in 0..lit.len() {
        assert_expected(
            &r,
            i,
            Vec3::ONE,
            "a bottle's lit side is not shadowed by itself",
        );
    }
}

#[test]
fn figure_5_the_scarf_casts_neutral_grey_and_the_gel_red() {
    let scene = load("scenes/scarf_gel/scarf_gel.toml");
    let ctx = context();
    // Shadow centres: the light travels (0.25, -1, 0.35), so a caster at 0.5 m lands
    // (0.125, 0, 0.175) further along.
    let scarf: Vec<Vec3> = grid(-0.5, -0.3, 0.0, 0.05, 0.3, 3);
    let gel: Vec<Vec3> = grid(0.3, 0.5, 0.0, 0.05, 0.3, 3);
    let r = probe_up(
        &ctx,
        &scene,
        "cssm2",
        &[scarf.clone(), gel.clone()].concat(),
        SEEDS,
    );
    let coverage = scarf_gel::scarf_coverage();
    for i in 0..scarf.len() {
        assert_expected(&r, i, Vec3::splat(1.0 - coverage), "the scarf's shadow");
    }
    for i in 0..gel.len() {
        assert_expected(&r, scarf.len() + i, t(scarf_gel::GEL_T), "the gel's shadow");
    }
}

#[test]
fn figure_8_surfaces_lie_under_two_or_three_translucent_shadows() {
    let scene = load("scenes/building/building.toml");
    let (lr, ur, gf) = (
        t(building::LOWER_ROOF_T),
        t(building::UPPER_ROOF_T),
        t(building::GLASS_FLOOR_T),
    );
    // Ground floor under the mezzanine, away from the walls' shadows.
    let under_three = grid(-4.5, -1.5, 0.0, -2.5, 1.0, 6);
    let seen = cssm2_against_reference(&scene, &under_three, "building: under the glass floor");
    assert!(
        seen.iter()
            .any(|&v| (v - lr * ur * gf).abs().max_element() < 1e-3),
        "no point under both roofs and the glass floor: {seen:?}"
    );
    // The mezzanine itself, under both roofs.
    let mezzanine = grid(-4.5, -1.5, building::GLASS_FLOOR_Y, -2.5, 2.0, 6);
    let seen = cssm2_against_reference(&scene, &mezzanine, "building: the glass floor");
    assert!(
        seen.iter()
            .any(|&v| (v - lr * ur).abs().max_element() < 1e-3),
        "no point on the mezzanine under both roofs: {seen:?}"
    );
}

#[test]
fn the_generated_million_triangle_scene_loads_and_renders() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("game");
    cssm::generate::generate("game", &dir).unwrap();
    let mut scene = cssm::scene::config::load(&dir.join("game.toml")).unwrap();
    assert!(
        scene.triangle_count() >= 1_000_000,
        "{}",
        scene.triangle_count()
    );
    scene.image_size = (320, 180);
    scene.shadow_map_size = 1024;
    let ctx = context();
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: 1024,
        ..Default::default()
    };
    let method = cssm::methods::create("cssm2", &ctx, &gpu_scene, &options).unwrap();
    let out = cssm::receivers::camera::render(&ctx, &scene, &gpu_scene, method.as_ref()).unwrap();
    // The lower half of the view is terrain and trees, lit: not the clear colour.
    let lower = &out.image[(out.image.len() / 2)..];
    let bright = lower.chunks_exact(4).filter(|p| p[1] > 40).count();
    assert!(bright > lower.len() / 8, "{bright} lit pixels");
}
