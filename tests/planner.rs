//! The planner's shortcuts change no pixel: for each sample scene without cut-outs, the planned
//! pipeline (skipped passes, culled casters, the single camera pass, direct depth-to-colour)
//! gives the same image as the full one (`--no-plan`) for the same seed; a scene without
//! translucent casters takes the Williams path and gives Williams's image; frustum culling drops
//! what lies outside the light. Cut-outs (the per-material plan) change the image within noise
//! only: tests/caster_classes.rs.

mod common;

use common::*;
use cssm::gpu::scene::GpuScene;
use cssm::methods::{self, Cssm2Copy, MethodOptions};
use cssm::scene::Scene;

fn render(scene: &Scene, algo: &str, plan: bool, copy: Cssm2Copy) -> (Vec<[f32; 4]>, Vec<String>) {
    let ctx = context();
    let gpu_scene = GpuScene::upload(&ctx, scene).unwrap();
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        plan,
        cssm2_copy: copy,
        ..Default::default()
    };
    let method = methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
    let out = cssm::receivers::camera::render(&ctx, scene, &gpu_scene, method.as_ref()).unwrap();
    (
        out.radiance,
        out.timings.into_iter().map(|(n, _)| n).collect(),
    )
}

fn small(path: &str) -> Scene {
    let mut s = load(path);
    s.image_size = (160, 90);
    s.shadow_map_size = 512;
    s
}

#[test]
fn planned_and_full_pipelines_give_identical_images_on_every_sample_scene() {
    for path in [
        "scenes/analytic/analytic.toml",
        "scenes/bottles/bottles.toml",
        "scenes/scarf_gel/scarf_gel.toml",
        "scenes/building/building.toml",
        "scenes/hall/hall_fog.toml",
        "scenes/smoke_pipes/smoke_pipes.toml",
    ] {
        let mut scene = small(path);
        // The scarf's threads are a cut-out: through the translucent pass as in the full
        // pipeline, the shortcuts alone must change no pixel.
        for m in &mut scene.materials {
            if m.caster_class() == cssm::scene::caster_class::CasterClass::Cutout {
                m.forced_class = Some(cssm::scene::caster_class::CasterClass::Stochastic);
            }
        }
        let (planned, passes) = render(&scene, "cssm2", true, Cssm2Copy::Direct);
        let (full, full_passes) = render(&scene, "cssm2", false, Cssm2Copy::Direct);
        assert!(
            planned == full,
            "{path}: the planned image differs from the full pipeline's"
        );
        // The full pipeline always takes the two-pass camera path.
        assert!(
            full_passes.iter().any(|p| p == "camera translucent"),
            "{full_passes:?}"
        );
        // The paper's copy pass and the direct write leave the same map.
        let (copied, copy_passes) = render(&scene, "cssm2", true, Cssm2Copy::Pass);
        assert!(
            copied == planned,
            "{path}: copy pass and direct write differ"
        );
        if cssm::gpu::scene::GpuScene::upload(&context(), &scene)
            .unwrap()
            .has_opaque()
        {
            assert!(
                copy_passes.iter().any(|p| p.contains("copy depth")),
                "{copy_passes:?}"
            );
            assert!(
                !passes.iter().any(|p| p.contains("copy depth")),
                "{passes:?}"
            );
        }
    }
}

#[test]
fn a_scene_without_translucent_casters_takes_the_williams_path() {
    // The analytic board's floor and brick only: every translucent material made opaque.
    let mut scene = small("scenes/analytic/analytic.toml");
    for m in &mut scene.materials {
        m.transmission = glam::Vec3::ZERO;
        m.alpha = 1.0;
        m.alpha_map = None;
    }
    for algo in ["cssm2", "cssm1", "end10", "gos04", "fil09", "cssm2-msaa"] {
        if !runnable(&context(), algo) {
            continue;
        }
        let (planned, passes) = render(&scene, algo, true, Cssm2Copy::Direct);
        let (williams, _) = render(&scene, "wil78", true, Cssm2Copy::Direct);
        assert_eq!(passes, ["wil78 depth", "camera opaque"], "{algo}");
        assert!(
            planned == williams,
            "{algo}: the planned image is not Williams's"
        );
        // Unplanned, the method runs its own passes.
        let (_, full) = render(&scene, algo, false, Cssm2Copy::Direct);
        assert!(
            !full.contains(&"wil78 depth".to_string()),
            "{algo}: {full:?}"
        );
    }
}

#[test]
fn a_scene_without_opaque_casters_skips_the_depth_pass_with_the_same_image() {
    let mut scene = small("scenes/analytic/analytic.toml");
    // Drop the floor and the brick.
    let opaque: Vec<usize> = scene
        .materials
        .iter()
        .enumerate()
        .filter(|(_, m)| !m.is_translucent())
        .map(|(i, _)| i)
        .collect();
    scene.meshes.retain(|m| !opaque.contains(&m.material));
    let (planned, passes) = render(&scene, "cssm2", true, Cssm2Copy::Direct);
    let (full, full_passes) = render(&scene, "cssm2", false, Cssm2Copy::Direct);
    let shadow_opaque = |ps: &[String]| ps.iter().any(|p| p.starts_with("cssm2 opaque"));
    assert!(!shadow_opaque(&passes), "{passes:?}");
    assert!(shadow_opaque(&full_passes), "{full_passes:?}");
    assert!(planned == full);
}

#[test]
fn casters_outside_the_light_frustum_are_culled_without_changing_the_image() {
    // A narrow spot over the board's middle: the screen and the green pane fall outside its
    // frustum (the depth range is fitted to all geometry, but the sides are the cone's).
    let mut scene = small("scenes/analytic/analytic.toml");
    scene.light.kind = cssm::scene::LightKind::Spot {
        position: glam::Vec3::new(0.0, 12.0, 0.0),
        direction: glam::Vec3::NEG_Y,
        cone_angle_deg: 25.0,
    };
    let ctx = context();
    let gpu_scene = GpuScene::upload(&ctx, &scene).unwrap();
    let shadow_pass = cssm::methods::casters::ShadowPass::new(&ctx);
    shadow_pass.update(&ctx, &scene.shadow_light(), 1);
    let inside = gpu_scene
        .draws
        .iter()
        .filter(|d| shadow_pass.casts(d))
        .count();
    assert!(
        inside > 0 && inside < gpu_scene.draws.len(),
        "{inside} of {}",
        gpu_scene.draws.len()
    );
    // The floor spans the whole frustum: never culled.
    assert!(gpu_scene
        .draws
        .iter()
        .any(|d| d.bounds.1.x - d.bounds.0.x > 15.0 && shadow_pass.casts(d)));
    let (planned, _) = render(&scene, "cssm2", true, Cssm2Copy::Direct);
    let (full, _) = render(&scene, "cssm2", false, Cssm2Copy::Direct);
    assert!(planned == full, "culling changed the image");
}
