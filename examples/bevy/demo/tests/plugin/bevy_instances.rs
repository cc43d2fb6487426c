//! 10,000 glass instances (one mesh, one material: Bevy batches them) above the camera, out of its
//! view: every square's shadow is on the floor through the kit's phase on Bevy's light views,
//! culled per cascade and drawn as instances. Under a square's shadow the ratio is its
//! transmittance 1 - alpha (1 - t) (the paper's eq. 1), between squares 1 (as bevy_glass.rs:
//! kit-on over kit-off over seeds). The frame time and memory with them are the demo binary's
//! `--instances` report (docs/engines.md), not timed here.

use crate::common::{off_reference, patch, pixels, point, ratios};
use bevy::prelude::*;
use cssm_bevy_demo::demo::{
    field_centre, on_floor, spawn_field, spawn_stage, FIELD_PANE, FIELD_PITCH,
};
use cssm_bevy_demo::headless::DemoApp;

const WIDTH: u32 = 512;
const HEIGHT: u32 = 288;
const SIDE: u32 = 100;

#[test]
fn ten_thousand_glass_instances_out_of_view_cast_their_squares() {
    let _app = crate::common::one_app_at_a_time();
    let mut demo = DemoApp::with_scene(
        WIDTH,
        HEIGHT,
        1024,
        |commands, meshes, materials, target| {
            spawn_stage(commands, meshes, materials, Some(target));
            spawn_field(commands, meshes, materials, SIDE);
        },
    );
    eprintln!("adapter: {}", demo.adapter());
    let casters = {
        let world = demo.app.world_mut();
        let mut q = world.query::<&cssm_bevy::CssmKitCaster>();
        q.iter(world).count()
    };
    assert_eq!(
        casters,
        (SIDE * SIDE) as usize,
        "every square is a kit caster"
    );
    // Squares whose shadows land on the floor in view, near and far; the gap diagonal to each.
    let under = |name, i, j| {
        let p = on_floor(field_centre(SIDE, i, j));
        point(name, p.x, p.z, 1)
    };
    let beside = |name, i, j| {
        let p = on_floor(field_centre(SIDE, i, j) + Vec3::new(0.5, 0.0, 0.5) * FIELD_PITCH);
        point(name, p.x, p.z, 1)
    };
    let points = [
        under("under square (55, 47)", 55, 47),
        beside("between squares, beside (55, 47)", 55, 47),
        under("under square (57, 45)", 57, 45),
        beside("between squares, beside (57, 45)", 57, 45),
        under("under square (53, 48)", 53, 48),
        beside("between squares, beside (53, 48)", 53, 48),
        under("under square (58, 48)", 58, 48),
        beside("between squares, beside (58, 48)", 58, 48),
    ];
    let expected: Vec<Vec3> = (0..points.len())
        .map(|k| {
            if k % 2 == 0 {
                FIELD_PANE.transmittance()
            } else {
                Vec3::ONE
            }
        })
        .collect();
    let at = pixels(&mut demo, &points);
    let (ratios, kit) = ratios(&mut demo, &points, &at);
    let lit = patch(&kit, at[1], 1);
    assert!(
        lit.min_element() > 0.1,
        "the floor between squares is lit: {lit}"
    );
    // 5 standard errors plus 0.03 (common::off_reference): a square's shadow is 0.3 m across,
    // about 10 pixels here.
    let failures = off_reference(&points, &ratios, &expected);
    assert!(
        failures.is_empty(),
        "regions off their expected colour: {failures:?}"
    );
}
