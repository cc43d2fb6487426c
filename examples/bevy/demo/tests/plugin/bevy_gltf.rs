//! A glTF scene as an exporter writes it, loaded by Bevy's own glTF loader and spawned with
//! `WorldAssetRoot`, with `CssmPlugin` and nothing per entity: the plugin finds its glass, makes
//! its materials receivers and casts in every cascade of Bevy's defaults.
//!
//! The scene is `scenes/gltf_panes` (transmission glass, `BLEND` panes overlapping, a `MASK`
//! checker fence, a volume block and a pane 40 m away, its own sun straight down and its own
//! camera). The expected colours are the harness's exact reference (`cssm::reference`, a CPU
//! ray cast through the same file read by the harness's own glTF loader, independent of Bevy), at
//! floor points named by what lies above them (the three.js test's points, tests/web/three.mjs).
//!
//! The kit's term is measured as a ratio: the frame with the kit's shadows over the frame without
//! (same Bevy lighting, same pixels; the glass is a `NotShadowCaster` in both), so Bevy's shading
//! cancels and the kit's visibility remains. The fence is Bevy's own (a cut-out): its holes and
//! solid cells are read in the kit's frame against the open floor beside them.

use crate::common::*;
use bevy::gltf::GltfMaterialName;
use bevy::light::NotShadowCaster;
use bevy::prelude::*;
use cssm_bevy::classify::{classify, CasterClass};
use cssm_bevy::{CssmKitCaster, CssmSource};
use cssm_bevy_demo::headless::DemoApp;

/// gltf_panes with the plugin and nothing per entity: 5 of its 7 materials are glass.
fn loaded_app() -> DemoApp {
    DemoApp::gltf(
        WIDTH,
        HEIGHT,
        2048,
        &scenes().join("gltf_panes/gltf_panes.gltf"),
        Some(5),
    )
}

/// The plugin's mapping (on the `StandardMaterial`s Bevy's loader built) gives each material the
/// class, t and alpha the harness's mapping gives it (on its own read of the file).
fn check_mapping(demo: &mut DemoApp, scene: &cssm::scene::Scene) {
    let world = demo.app.world_mut();
    let mut seen = Vec::new();
    let mut query = world.query::<(
        &GltfMaterialName,
        &CssmSource,
        Option<&CssmKitCaster>,
        Has<NotShadowCaster>,
    )>();
    let loaded: Vec<_> = query
        .iter(world)
        .map(|(name, source, marked, not_shadow)| {
            let materials = world.resource::<Assets<StandardMaterial>>();
            let material = materials
                .get(&source.0)
                .expect("a source is loaded")
                .clone();
            (name.0.clone(), material, marked.copied(), not_shadow)
        })
        .collect();
    for (name, material, marked, not_shadow) in loaded {
        let harness = scene
            .materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("the harness has material {name}"));
        let (row, class) = classify(&material, None);
        let rule = cssm_bevy::classify::RULES[row].name;
        let harness_class = harness.caster_class();
        let ok = match class {
            CasterClass::Kit { t, alpha } => {
                harness_class == cssm::scene::caster_class::CasterClass::Stochastic
                    && (t - Vec3::from_array(harness.transmission.to_array()))
                        .abs()
                        .max_element()
                        < 1e-4
                    && (alpha - harness.alpha).abs() < 1e-4
            }
            CasterClass::Bevy => {
                harness_class != cssm::scene::caster_class::CasterClass::Stochastic
            }
            CasterClass::None => false,
        };
        eprintln!(
            "{name:>12}: {rule} {class:?}; harness {} t {} alpha {}{}",
            harness_class.label(),
            harness.transmission,
            harness.alpha,
            if ok { "" } else { "  DIFFERENT" }
        );
        assert!(ok, "{name}: the plugin's mapping and the harness's differ");
        // And what the plugin attached to the entity says the same.
        match class {
            CasterClass::Kit { t, alpha } => {
                let marked = marked.unwrap_or_else(|| panic!("{name} is marked a kit caster"));
                assert_eq!(
                    (marked.t, marked.alpha),
                    (t, alpha),
                    "{name}'s CssmKitCaster"
                );
                assert!(not_shadow, "{name} is out of Bevy's shadow pass");
            }
            _ => assert!(
                marked.is_none() && !not_shadow,
                "{name} stays in Bevy's shadow pass"
            ),
        }
        seen.push(name);
    }
    seen.sort();
    seen.dedup();
    assert_eq!(
        seen.len(),
        7,
        "every material of gltf_panes was compared: {seen:?}"
    );
}

#[test]
fn a_loaded_gltf_casts_coloured_shadows_in_every_cascade_with_nothing_per_entity() {
    let _app = crate::common::one_app_at_a_time();
    let mut demo = loaded_app();
    eprintln!("adapter: {}", demo.adapter());
    let scene = harness_scene(&scenes().join("gltf_panes/gltf_panes.toml"));
    check_mapping(&mut demo, &scene);
    let kit_points = [
        point("under the red transmission glass", -4.0, 0.2, 2),
        point("under the blue BLEND pane only", -0.5, 0.0, 2),
        point("under the blue and green overlap", 0.5, -0.3, 2),
        point("under the green BLEND pane only", 1.5, 0.3, 2),
        point("under the amber volume block", -4.0, -4.0, 1),
        point("under the pane 40 m away", 0.2, -40.0, 0),
        point("open floor", 2.5, -2.5, 2),
    ];
    let expected = reference(&scene, &kit_points);
    let fence = [
        point("under a solid fence cell", 4.5, -1.5, 1),
        point("under a fence hole", 5.5, -1.5, 1),
        point("under a third solid fence cell", 4.5, 0.5, 1),
        point("under a second fence hole", 5.5, 0.5, 1),
    ];
    let fence_open = point("open floor beside the fence", 3.0, 1.5, 1);
    let kit_pixels = pixels(&mut demo, &kit_points);
    let fence_pixels = pixels(&mut demo, &fence);
    let fence_open_pixel = pixels(&mut demo, std::slice::from_ref(&fence_open))[0];
    // The far pane's shadow lies past Bevy's second cascade (its default bounds, the light's own
    // CascadeShadowConfig): the plugin casts beyond cascade 0.
    {
        let world = demo.app.world_mut();
        let bounds = world
            .query::<&bevy::light::CascadeShadowConfig>()
            .single(world)
            .expect("the glTF's sun")
            .bounds
            .clone();
        let transform = world
            .query_filtered::<&GlobalTransform, With<Camera3d>>()
            .single(world)
            .expect("the glTF's camera");
        let depth = -(transform.to_matrix().inverse() * kit_points[5].world.extend(1.0)).z;
        eprintln!("cascade bounds {bounds:?}; the far pane's shadow at view depth {depth:.1} m");
        assert_eq!(bounds.len(), 4, "Bevy's default: 4 cascades");
        assert!(
            depth > bounds[1],
            "the far pane's shadow is in cascade 2 or 3"
        );
    }

    let (ratios, kit) = ratios(&mut demo, &kit_points, &kit_pixels);
    let mut failures = off_reference(&kit_points, &ratios, &expected);
    // The fence is Bevy's own cut-out shadow, in the kit's frame too.
    let open = patch(&kit, fence_open_pixel, fence_open.radius);
    assert!(
        open.min_element() > 0.05,
        "the floor beside the fence is lit: {open}"
    );
    for (p, at) in fence.iter().zip(&fence_pixels) {
        let v = patch(&kit, *at, p.radius) / open;
        let solid = p.name.contains("solid");
        let ok = if solid {
            v.max_element() < 0.05
        } else {
            (v - Vec3::ONE).abs().max_element() < 0.1
        };
        eprintln!(
            "{:>36}: {v:.3} of the open floor, expected {}{}",
            p.name,
            if solid { "0" } else { "1" },
            if ok { "" } else { "  FAIL" }
        );
        if !ok {
            failures.push(p.name);
        }
    }
    assert!(
        failures.is_empty(),
        "points off their expected colour: {failures:?}"
    );
}
