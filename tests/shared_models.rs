//! The real models of ../shared/scenes (not part of the repository; skipped with a note where
//! the folder is absent): Sibenik's stone roof blocks a noon sun and its rose window colours
//! the nave floor; Scrub Pine's needles cast partial neutral shadows and its JPEG bark loads;
//! the Cornell box's grey glass sphere casts grey. CSSM2 is checked against the independent CPU
//! ray cast where that is uniform over the lookup's footprint.

mod common;

use common::*;
use cssm::reference::Reference;
use cssm::scene::Scene;
use glam::Vec3;

const SEEDS: u32 = 16;

/// Points dropped straight down from `above` onto the first surface below each (x, z).
fn floor_points(reference: &Reference, xs: &[f32], zs: &[f32], above: f32) -> Vec<Vec3> {
    let mut out = Vec::new();
    for &x in xs {
        for &z in zs {
            if let Some((p, _)) = reference.first_hit(Vec3::new(x, above, z), Vec3::NEG_Y) {
                out.push(p);
            }
        }
    }
    out
}

fn steps(lo: f32, hi: f32, n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| lo + (hi - lo) * (i as f32 + 0.5) / n as f32)
        .collect()
}

/// Sibenik with the light straight down (noon), from a scene file beside the test output.
fn sibenik_noon(shared: &std::path::Path) -> Scene {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("sibenik_noon");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("noon.toml"),
        format!(
            "obj = {:?}\nshadow_map_size = 2048\n[light]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n",
            shared.join("sibenik/sibenik.obj").canonicalize().unwrap()
        ),
    )
    .unwrap();
    cssm::scene::config::load(&dir.join("noon.toml")).unwrap()
}

#[test]
fn sibenik_at_noon_gets_no_light_through_the_stone_roof() {
    let Some(shared) = shared_scenes() else {
        return;
    };
    let scene = sibenik_noon(&shared);
    // Every stone material carries the 3ds Max defaults (Tf 1 1 1, d 1, Tr 0, illum 2): opaque.
    for name in ["kamen_zid", "stupovi", "pod", "sprljci", "zid_vani"] {
        let m = scene.materials.iter().find(|m| m.name == name).unwrap();
        assert!(!m.is_translucent(), "{name} must be opaque");
    }
    let reference = Reference::new(&scene);
    // The nave floor, found from inside (below the vaults).
    let points = floor_points(
        &reference,
        &steps(-17.0, 12.0, 12),
        &steps(-4.5, 4.5, 5),
        -6.0,
    );
    assert!(points.len() > 40, "{} floor points", points.len());
    let ctx = context();
    let r = probe_up(&ctx, &scene, "cssm2", &points, 4);
    for (i, p) in points.iter().enumerate() {
        assert_eq!(reference.visibility(*p), Vec3::ZERO, "the roof above {p}");
        assert_expected(&r, i, Vec3::ZERO, "nave floor under the stone roof at noon");
    }
}

#[test]
fn sibenik_rose_window_throws_its_colours_onto_the_nave_floor() {
    let Some(_) = shared_scenes() else { return };
    let scene = load("scenes/shared/sibenik.toml");
    let reference = Reference::new(&scene);
    // The patch the 40-degree western sun throws through the rose window.
    let points = floor_points(
        &reference,
        &steps(-6.0, -2.0, 24),
        &steps(-2.5, 2.5, 24),
        -8.0,
    );
    // Which coloured pane each point's own light ray crosses (and nothing else).
    let glass = [
        "staklo_zeleno",
        "staklo_plavo",
        "staklo_zuto",
        "staklo_crveno",
    ];
    let mut colours = std::collections::BTreeMap::new();
    for p in &points {
        if let [only] = reference.casters_towards_light(*p).as_slice() {
            let name = &scene.materials[*only as usize].name;
            if glass.contains(&name.as_str()) {
                *colours.entry(name.clone()).or_insert(0) += 1;
            }
        }
    }
    eprintln!("points lit through one coloured pane: {colours:?}");
    // (The yellow pieces, 80 triangles, are too small for this grid.)
    assert!(
        colours.len() >= 3,
        "the coloured glasses light the floor: {colours:?}"
    );
    // Everywhere in the patch, edges included: CSSM2's mean is the exact expectation of its
    // 13-tap lookup (the reference at the texels the taps read).
    let ctx = context();
    let r = probe_up(&ctx, &scene, "cssm2", &points, SEEDS);
    let mut coloured = 0;
    for (i, p) in points.iter().enumerate() {
        let expected =
            reference.cssm2_expectation(&scene, *p, Some(Vec3::Y), scene.shadow_map_size, 1.0, 1.0);
        if expected.max_element() - expected.min_element() > 0.1 {
            coloured += 1;
        }
        assert_expected_binomial(
            &r,
            i,
            expected,
            13.0,
            "the rose window's light on the floor",
        );
    }
    assert!(coloured > 20, "only {coloured} points see coloured light");
}

#[test]
fn scrub_pine_needles_cast_partial_neutral_shadows_and_the_jpeg_bark_loads() {
    let Some(_) = shared_scenes() else { return };
    let scene = load("scenes/shared/scrub_pine.toml");
    let bark = scene
        .materials
        .iter()
        .find(|m| m.name == "SoftPineBark")
        .unwrap();
    let texture = bark.albedo_map.as_ref().expect("Piney.jpg decodes");
    assert!(texture.width > 16 && texture.height > 16);
    let needles = material(&scene, "SoftPine2");
    assert!(
        needles.alpha_map.is_some(),
        "needle coverage from map_Kd's alpha"
    );
    assert_eq!(needles.transmission, Vec3::ZERO);
    let reference = Reference::new(&scene);
    // Ground points in the crown's shadow: the light travels (0.45, -0.8, 0.4).
    let ground = floor_points(
        &reference,
        &steps(0.0, 500.0, 14),
        &steps(-100.0, 400.0, 14),
        5.0,
    );
    let partial: Vec<Vec3> = ground
        .into_iter()
        .filter(|p| {
            let v = reference.visibility(*p);
            v.x > 0.15 && v.x < 0.85 && reference.casters_towards_light(*p).len() > 1
        })
        .collect();
    assert!(
        partial.len() >= 10,
        "{} partially shadowed ground points",
        partial.len()
    );
    let ctx = context();
    let r = probe_up(&ctx, &scene, "cssm2", &partial, SEEDS);
    // Per point the GPU reads the coverage mip that matches its shadow-map texel while the
    // reference samples level 0 at one point, so their values differ point by point (the means
    // agree); what the needles must do is cast a partial shadow that is neutral: the three
    // channels are independent draws of the same expectation (t = 0), so they agree within
    // K_SIGMA two-sample standard errors.
    let mut partial_points = 0;
    for (i, p) in partial.iter().enumerate() {
        let (m, se) = (r.mean[i], r.std_error(i));
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            let bound = K_SIGMA * (se[a] * se[a] + se[b] * se[b]).sqrt() + DETERMINISTIC_EPS;
            assert!(
                (m[a] - m[b]).abs() <= bound,
                "needles tint the shadow at {p}: {m} (bound {bound})"
            );
        }
        if m.x > 0.02 && m.x < 0.98 {
            partial_points += 1;
        }
    }
    // Solid card shadows (coverage ignored) would give 0 everywhere.
    assert!(
        2 * partial_points > partial.len(),
        "only {partial_points} of {} points are partly lit",
        partial.len()
    );
}

#[test]
fn cornell_box_grey_glass_sphere_casts_grey() {
    let Some(_) = shared_scenes() else { return };
    let scene = load("scenes/shared/cornell_box.toml");
    let glass = scene
        .materials
        .iter()
        .find(|m| m.name == "rightSphere")
        .unwrap();
    assert_eq!(glass.transmission, Vec3::splat(0.1), "Tf 0.1 with illum 7");
    let mirror = scene
        .materials
        .iter()
        .find(|m| m.name == "leftSphere")
        .unwrap();
    assert!(!mirror.is_translucent(), "illum 5 without Tf is opaque");
    // The floor straight under the glass sphere's centre (0.445, 0.33, 0.375): the light from
    // (0, 1.55, 0) crosses both of its walls, t^2 = 0.01 in every channel.
    let reference = Reference::new(&scene);
    let p = Vec3::new(0.62, 0.0, 0.52);
    let exact = reference.visibility(p);
    assert!(
        (exact - Vec3::splat(0.01)).abs().max_element() < 1e-4,
        "{exact}"
    );
}

#[test]
fn flight_helmet_gltf_loads_as_distributed_and_the_exact_map_beats_black_lenses() {
    let Some(shared) = shared_scenes() else {
        return;
    };
    assert!(shared.join("flight-helmet/FlightHelmet.gltf").is_file());
    let mut scene = load("scenes/shared/flight_helmet.toml");
    // Five opaque PBR materials, LensesMat BLEND (stochastic), the ground and glTF's default.
    for m in &scene.materials {
        let expected = if m.name == "LensesMat" {
            cssm::scene::caster_class::CasterClass::Stochastic
        } else {
            cssm::scene::caster_class::CasterClass::Opaque
        };
        assert_eq!(m.caster_class(), expected, "{}", m.name);
    }
    let lenses = material(&scene, "LensesMat");
    assert!(
        lenses.alpha_map.is_some(),
        "coverage from the base colour's alpha"
    );
    // Their t is the base colour texture's rgb texel by texel (the BLEND row), not a mean.
    let map = lenses
        .transmission_map
        .as_ref()
        .expect("the lenses' t comes from their base colour texture");
    assert!(map
        .texture
        .path
        .to_string_lossy()
        .ends_with("#/materials/5/transmission"));
    assert_eq!(lenses.transmission, Vec3::ONE, "baseColorFactor is white");
    assert!(
        !scene.warnings.iter().any(|w| w.contains("/materials/5")),
        "{:?}",
        scene.warnings
    );
    assert!(scene
        .load_times
        .iter()
        .any(|(s, _)| s.starts_with("parse glTF")));
    // The exact deep map against Williams 78 (the lenses cast black) over both populations of
    // the camera's shading points: both deterministic, so the comparison has no noise.
    scene.image_size = (320, 180);
    let ctx = context();
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let reference = Reference::new(&scene);
    let points =
        cssm::studies::accuracy::Populations::find(&ctx, &scene, &gpu_scene, &reference).unwrap();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let rmse = |algo: &str| {
        let method = cssm::methods::create_for(algo, &ctx, &scene, &gpu_scene, &options).unwrap();
        cssm::studies::accuracy::evaluate(&ctx, &scene, &gpu_scene, method.as_ref(), &points, 1)
            .unwrap()
    };
    let (deep, wil78) = (rmse("deep"), rmse("wil78"));
    eprintln!(
        "Flight Helmet: deep RMSE {} (translucent {:?}), wil78 {} ({:?})",
        deep.rmse, deep.rmse_translucent, wil78.rmse, wil78.rmse_translucent
    );
    assert!(deep.translucent_points > 0, "the lenses are in view");
    assert!(
        deep.rmse < wil78.rmse,
        "{} against {}",
        deep.rmse,
        wil78.rmse
    );
    assert!(
        deep.rmse_translucent.unwrap() < wil78.rmse_translucent.unwrap(),
        "behind the lenses"
    );
}
