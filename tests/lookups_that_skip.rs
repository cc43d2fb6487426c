//! CSSM2's lookups that skip (`--tiles`, wgsl/cssm2_tiles.wgsl): where no stochastic caster's
//! fragment landed within the taps' reach, the lookup is Williams's 9-tap PCF of the same opaque
//! depth; elsewhere it is the 13-tap lookup of the same colour map, bit for bit.

mod common;

use common::*;
use cssm::methods::MethodOptions;
use glam::Vec3;

#[test]
fn tiled_lookups_are_williams_away_from_glass_and_cssm2_near_it() {
    let ctx = context();
    let mut scene = load("scenes/atlas/atlas.toml");
    scene.shadow_map_size = 512;
    let points: Vec<Vec3> = (0..60)
        .flat_map(|i| {
            (0..60).map(move |k| Vec3::new(-15.0 + i as f32 * 0.5, 0.01, -15.0 + k as f32 * 0.5))
        })
        .collect();
    let options = |tiles: u32| MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        tile_texels: tiles,
        ..Default::default()
    };
    let tiled = probe_scene(&ctx, &scene, "cssm2", &options(32), &points, 1);
    let cssm2 = probe_scene(&ctx, &scene, "cssm2", &options(0), &points, 1);
    let williams = probe_scene(&ctx, &scene, "wil78", &options(0), &points, 1);
    let same = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-6;
    let (mut as_williams, mut as_cssm2) = (0, 0);
    for (i, point) in points.iter().enumerate() {
        let (t, c, w) = (tiled.mean[i], cssm2.mean[i], williams.mean[i]);
        assert!(
            same(t, w) || same(t, c),
            "{point:?}: tiled {t} is neither Williams's {w} nor CSSM2's {c}"
        );
        as_williams += (same(t, w) && !same(t, c)) as usize;
        as_cssm2 += (same(t, c) && !same(t, w)) as usize;
    }
    eprintln!(
        "{as_williams} points as Williams, {as_cssm2} as CSSM2, of {}",
        points.len()
    );
    // Both kinds of region exist where the two lookups disagree: the cut-out and opaque shadows
    // far from the water and the greenhouse, and the coloured shadows near them.
    assert!(
        as_williams > points.len() / 20,
        "{as_williams} points took Williams's lookup"
    );
    assert!(
        as_cssm2 > points.len() / 100,
        "{as_cssm2} points took CSSM2's lookup"
    );
}

#[test]
fn tile_sides_below_the_lookups_reach_are_refused() {
    let ctx = context();
    let scene = load("scenes/atlas/atlas.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    for bad in [8, 16, 48] {
        let options = MethodOptions {
            tile_texels: bad,
            ..Default::default()
        };
        let err = match cssm::methods::create("cssm2", &ctx, &gpu_scene, &options) {
            Ok(_) => panic!("--tiles {bad} accepted"),
            Err(e) => format!("{e:#}"),
        };
        assert!(
            err.contains(&format!("--tiles {bad}")) && err.contains("32"),
            "{err}"
        );
    }
}
