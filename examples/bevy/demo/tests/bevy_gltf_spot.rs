//! A spot light's coloured shadow: gltf_panes as Bevy's glTF loader spawns it, its sun turned
//! off and a shadow-casting `SpotLight` added above the panes (the game's own light), nothing per
//! entity for the kit. Against the harness's exact reference for the same glTF under the same
//! spot (`cssm::reference`), at the three.js test's spot points (tests/web/three.mjs).

mod common;

use bevy::prelude::*;
use common::*;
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
    let mut demo = DemoApp::gltf(
        WIDTH,
        HEIGHT,
        1024,
        &scenes().join("gltf_panes/gltf_panes.gltf"),
        Some(5),
    );
    eprintln!("adapter: {}", demo.adapter());
    {
        let world = demo.app.world_mut();
        let mut suns = world.query::<&mut DirectionalLight>();
        for mut sun in suns.iter_mut(world) {
            sun.illuminance = 0.0;
            sun.shadow_maps_enabled = false;
        }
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
    }
    let points = [
        point("under the blue BLEND pane only", -0.5, 0.0, 2),
        point("under the blue and green overlap", 0.5, -0.3, 2),
        point("under the green BLEND pane only", 1.5, 0.3, 2),
        point("open floor in the cone", 2.5, -2.5, 2),
    ];
    let expected = reference(&spot_scene(), &points);
    let at = pixels(&mut demo, &points);
    let (ratios, kit) = ratios(&mut demo, &points, &at);
    let open = patch(&kit, at[3], 2);
    assert!(
        open.min_element() > 0.02,
        "the spot lights the floor: {open}"
    );
    let failures = off_reference(&points, &ratios, &expected);
    assert!(
        failures.is_empty(),
        "points off their expected colour: {failures:?}"
    );
}
