//! A spot light's coloured shadow: gltf_panes as Bevy's glTF loader spawns it, its sun turned
//! off and a shadow-casting `SpotLight` added above the panes (the game's own light), nothing per
//! entity for the kit. Against the harness's exact reference for the same glTF under the same
//! spot (`cssm::reference`), at the three.js test's spot points (tests/web/three.mjs). Then the
//! sun again beside the spot: two shadow-casting lights, each light's term weighted by its own
//! map's visibility, so the ratio at a point is (S V_spot + D V_sun) / (S + D), S and D being the
//! spot's and the sun's radiance there without the kit's shadows (Bevy's frames with one light
//! and with both), each V the exact reference for that light.

use crate::common::*;
use bevy::prelude::*;
use cssm_bevy_demo::headless::DemoApp;

/// The spot: 12 m above the panes, straight down (the three.js test's, probe.js).
const SPOT_AT: Vec3 = Vec3::new(0.5, 12.0, 0.0);
/// Its half-angle in the harness's scene file and in Bevy (`SpotLight::outer_angle`).
const HALF_ANGLE_DEG: f32 = 36.0;

fn spot_scene() -> cssm::scene::Scene {
    let model = scenes().join("gltf_panes/gltf_panes.gltf");
    let model = std::fs::canonicalize(&model).expect("scenes/gltf_panes is in the repository");
    let file = std::env::temp_dir().join(format!("cssm-bevy-spot-{}.toml", std::process::id()));
    std::fs::write(
        &file,
        format!(
            "model = {:?}\nshadow_map_size = 1024\n[light]\ntype = \"spot\"\nposition = [{}, {}, {}]\ndirection = [0.0, -1.0, 0.0]\ncone_angle_deg = {}\n",
            model.display().to_string(),
            SPOT_AT.x,
            SPOT_AT.y,
            SPOT_AT.z,
            2.0 * HALF_ANGLE_DEG
        ),
    )
    .expect("the temporary folder is writable");
    let scene = harness_scene(&file);
    let _ = std::fs::remove_file(&file);
    scene
}

#[test]
fn a_spot_light_casts_the_glass_colours_the_exact_reference_gives() {
    let _app = crate::common::one_app_at_a_time();
    let mut demo = DemoApp::gltf(
        WIDTH,
        HEIGHT,
        1024,
        &scenes().join("gltf_panes/gltf_panes.gltf"),
        Some(5),
    );
    eprintln!("adapter: {}", demo.adapter());
    let sun = {
        let world = demo.app.world_mut();
        let mut suns = world.query::<&mut DirectionalLight>();
        let mut sun = suns.single_mut(world).expect("the glTF has one sun");
        let kept = sun.illuminance;
        sun.illuminance = 0.0;
        sun.shadow_maps_enabled = false;
        world.spawn((
            SpotLight {
                // About the glTF sun's illuminance on the floor 12 m below (lumens).
                intensity: 2.0e6,
                range: 40.0,
                outer_angle: HALF_ANGLE_DEG.to_radians(),
                inner_angle: 0.8 * HALF_ANGLE_DEG.to_radians(),
                shadow_maps_enabled: true,
                ..default()
            },
            Transform::from_translation(SPOT_AT).looking_at(Vec3::new(0.5, 0.0, 0.0), Vec3::Z),
        ));
        kept
    };
    let points = [
        point("under the blue BLEND pane only", -0.5, 0.0, 2),
        point("under the blue and green overlap", 0.5, -0.3, 2),
        point("under the green BLEND pane only", 1.5, 0.3, 2),
        // The spot's perspective widens the blue pane's shadow by 12 / 10: here it is under
        // the pane for the spot and 0.15 m beside the sun's (straight down) shadow of it.
        point("under the blue pane for the spot only", -1.15, 0.0, 1),
        point("open floor in the cone", 2.5, -2.5, 2),
    ];
    let expected = reference(&spot_scene(), &points);
    let at = pixels(&mut demo, &points);
    let (ratios, kit) = ratios(&mut demo, &points, &at);
    let open = patch(&kit, at[4], 2);
    assert!(
        open.min_element() > 0.02,
        "the spot lights the floor: {open}"
    );
    let mut failures = off_reference(&points, &ratios, &expected);

    // Both lights.
    demo.settings().enabled = false;
    let spot_only = demo.frame(SETTLE);
    {
        let world = demo.app.world_mut();
        let mut suns = world.query::<&mut DirectionalLight>();
        let mut light = suns.single_mut(world).expect("the glTF has one sun");
        light.illuminance = sun;
        light.shadow_maps_enabled = true;
    }
    let both_only = demo.frame(SETTLE);
    let sun_expected = reference(
        &harness_scene(&scenes().join("gltf_panes/gltf_panes.toml")),
        &points,
    );
    let combined: Vec<Vec3> = points
        .iter()
        .zip(&at)
        .zip(expected.iter().zip(&sun_expected))
        .map(|((p, at), (v_spot, v_sun))| {
            let s = patch(&spot_only, *at, p.radius);
            let both = patch(&both_only, *at, p.radius);
            let d = both - s;
            assert!(
                d.min_element() > 0.05 * both.max_element()
                    && s.min_element() > 0.05 * both.max_element(),
                "{}: both lights light it (spot {s}, sun {d})",
                p.name
            );
            (s * *v_spot + d * *v_sun) / both
        })
        .collect();
    let (both_ratios, _) = crate::common::ratios(&mut demo, &points, &at);
    eprintln!("spot and sun together:");
    failures.extend(off_reference(&points, &both_ratios, &combined));
    assert!(
        failures.is_empty(),
        "points off their expected colour: {failures:?}"
    );
}
