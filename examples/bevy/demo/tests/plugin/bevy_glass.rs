//! The plugin inside Bevy 0.19, headless (lavapipe in CI): the demo scene's glass casts CSSM2
//! shadows whose colours are computed from the scene, not from a previous run.
//!
//! Every region is measured as a ratio: the frame with the kit's shadows over the frame without
//! them (same Bevy lighting, same pixels), so Bevy's shading cancels and what remains is the kit's
//! visibility: under a pane its transmittance 1 - alpha (1 - t) per channel (the paper's eq. 1),
//! under both panes the product, 1 on the open floor and on the panes' own lit faces. The box's
//! shadow is Bevy's own and black in both frames (no ambient light).

use crate::common::mean_and_bound;
use bevy::prelude::*;
use cssm_bevy_demo::demo::{on_floor, BLUE, BOX_CENTRE, RED};
use cssm_bevy_demo::headless::{DemoApp, Frame};

use crate::common::{SEEDS, SETTLE};
/// Pixels either side of a region's centre (a 7 x 7 patch).
const PATCH: i32 = 3;

/// The mean over the 7 x 7 patch at `at`.
fn patch(frame: &Frame, at: Vec2) -> Vec3 {
    crate::common::patch(frame, at, PATCH)
}

struct Region {
    name: &'static str,
    world: Vec3,
    expected: Vec3,
}

#[test]
fn bevy_glass_casts_coloured_shadows_that_multiply_where_panes_overlap() {
    let _app = crate::common::one_app_at_a_time();
    let mut demo = DemoApp::new(256, 192, 1024);
    eprintln!("adapter: {}", demo.adapter());
    let regions = [
        Region {
            name: "under the red pane",
            world: on_floor(RED.centre + Vec3::new(-0.4, 0.0, 0.0)),
            expected: RED.transmittance(),
        },
        Region {
            name: "under both panes",
            world: on_floor(RED.centre + Vec3::new(0.4, 0.0, 0.0)),
            expected: RED.transmittance() * BLUE.transmittance(),
        },
        Region {
            name: "under the blue pane",
            world: on_floor(BLUE.centre + Vec3::new(0.3, 0.0, -0.1)),
            expected: BLUE.transmittance(),
        },
        Region {
            name: "open floor",
            world: Vec3::new(1.0, 0.0, 1.5),
            expected: Vec3::ONE,
        },
        Region {
            name: "the red pane's lit face",
            world: RED.centre + Vec3::new(-0.5, 0.0, -0.4),
            expected: Vec3::ONE,
        },
        Region {
            name: "the blue pane's lit face",
            world: BLUE.centre + Vec3::new(0.5, 0.0, -0.5),
            expected: Vec3::ONE,
        },
    ];
    let pixels: Vec<Vec2> = regions
        .iter()
        .map(|r| {
            let p = demo
                .pixel(r.world)
                .unwrap_or_else(|| panic!("{} is in view", r.name));
            assert!(
                p.x >= 4.0 && p.y >= 4.0 && p.x < 252.0 && p.y < 188.0,
                "{} at {p} is inside the image",
                r.name
            );
            p
        })
        .collect();
    let box_shadow = demo
        .pixel(on_floor(BOX_CENTRE + Vec3::new(0.0, 0.3, 0.0)))
        .unwrap();

    demo.settings().enabled = false;
    let bevy_only = demo.frame(SETTLE);
    demo.settings().enabled = true;
    let mut ratios = vec![Vec::new(); regions.len()];
    let mut kit_frames = Vec::new();
    for seed in 0..SEEDS {
        demo.settings().seed = seed;
        let frame = demo.frame(SETTLE);
        for (i, at) in pixels.iter().enumerate() {
            ratios[i].push(patch(&frame, *at) / patch(&bevy_only, *at));
        }
        kit_frames.push(frame);
    }

    let open = patch(&bevy_only, pixels[3]);
    assert!(open.min_element() > 0.1, "the open floor is lit: {open}");
    for frame in [&bevy_only, &kit_frames[0]] {
        let shadow = patch(frame, box_shadow);
        assert!(
            shadow.max_element() < 0.01 * open.min_element(),
            "the box's shadow is black (Bevy's own): {shadow} against {open}"
        );
    }
    let mut failures = Vec::new();
    for (region, samples) in regions.iter().zip(&ratios) {
        // 5 standard errors over the seeds, plus 0.02 because 16 seeds estimate the standard error
        // itself loosely (the three.js test's bound).
        let (mean, bound) = mean_and_bound(samples, 0.02);
        let ok = (mean - region.expected).abs().cmple(bound).all();
        eprintln!(
            "{:>26}: {mean:.3} expected {:.3} (bound {bound:.3}){}",
            region.name,
            region.expected,
            if ok { "" } else { "  FAIL" }
        );
        if !ok {
            failures.push(region.name);
        }
    }
    assert!(
        failures.is_empty(),
        "regions off their expected colour: {failures:?}"
    );
}
