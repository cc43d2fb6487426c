//! Issue 10's invariants over a small sweep (the full one is `cssm stress`, docs/stability.md):
//! no NaN or infinity, directly lit receivers get exactly 1, receivers behind an opaque box 0,
//! the floor under a stack of coloured sheets its exact product (all three colour formats), the
//! same answers with the scene moved 1e5 from the origin, and `probe` points without normals
//! taking the surface's normal so a floor lit at 45 degrees does not self-shadow.

mod common;

use common::*;
use cssm::studies::stress::cell::Cell;
use cssm::studies::stress::run_cell;
use glam::Vec3;

fn scratch(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("stability")
        .join(name)
}

fn assert_safe_outside_the_stack(cell: &Cell, name: &str) -> cssm::studies::stress::Row {
    let ctx = context();
    let row = run_cell(&ctx, cell, &scratch(name), "test", name);
    assert!(row.error.is_none(), "{name}: {:?}", row.error);
    assert_eq!(row.non_finite, 0, "{name}: NaN or infinity in the lookup");
    // Exactly 1 and exactly 0: an unoccluded receiver and one behind opaque stone.
    assert_eq!(row.acne, 0.0, "{name}: acne");
    assert_eq!(row.leak, 0.0, "{name}: leak");
    let under = row
        .under_stack_se
        .expect("the floor under the stack was probed");
    assert!(
        under <= cssm::studies::stress::STACK_LIMIT_SE,
        "{name}: the floor under the stack is {under} standard errors off"
    );
    row
}

#[test]
fn every_colour_format_is_exact_outside_and_unbiased_under_a_stack() {
    for format in [
        wgpu::TextureFormat::Rgba16Float,
        wgpu::TextureFormat::Rgb10a2Unorm,
        wgpu::TextureFormat::Rgba32Float,
    ] {
        let cell = Cell {
            format,
            sheets: 64,
            gap: 0.005,
            ..Cell::default()
        };
        assert_safe_outside_the_stack(&cell, &format!("{format:?}"));
    }
}

#[test]
fn the_answers_do_not_depend_on_where_the_scene_sits() {
    // 1e5: f32 positions round by 0.008 there, which the default bias's rounding term covers
    // (Scene::position_rounding_depth).
    for offset in [0.0, 1e5] {
        let cell = Cell {
            offset,
            ..Cell::default()
        };
        assert_safe_outside_the_stack(&cell, &format!("offset {offset}"));
    }
}

#[test]
fn a_spot_lights_perspective_depth_has_no_leaks_or_nan() {
    let ctx = context();
    let cell = Cell {
        spot: true,
        ..Cell::default()
    };
    let row = run_cell(&ctx, &cell, &scratch("spot"), "test", "spot");
    assert!(row.error.is_none(), "{:?}", row.error);
    assert_eq!(row.non_finite, 0);
    assert_eq!(row.leak, 0.0);
    // Perspective depth is not linear in the plane: the receiver plane comes from the
    // gradient at the point, so this checks that first order is enough across 13 taps.
    assert_eq!(row.acne, 0.0);
}

/// The receiver-plane bias resolves sheets 0.01 apart (light 60 degrees up, depth range about
/// 20 units) at a receiver on a sheet: each sheet t = 0.5, so one the bias hid would double
/// the light, tens of standard errors here. The constant-plus-slope bias this replaced was 11.5
/// standard errors off on 16 sheets 0.01 apart (docs/stability.md).
#[test]
fn receivers_inside_a_stack_see_exactly_the_sheets_above() {
    let ctx = context();
    for (algo, format, gap) in [
        ("cssm2", wgpu::TextureFormat::Rgba16Float, 0.01),
        ("cssm2", wgpu::TextureFormat::Rgba32Float, 0.001),
        ("cssm1", wgpu::TextureFormat::Rgba16Float, 0.01),
    ] {
        let name = format!("{algo} {format:?} gap {gap}");
        let cell = Cell {
            algo,
            format,
            sheets: 8,
            gap,
            sheet_material: Some((0.5, 1.0)),
            ..Cell::default()
        };
        let row = run_cell(&ctx, &cell, &scratch("inside"), "test", &name);
        assert!(row.error.is_none(), "{name}: {:?}", row.error);
        let inside = row.inside_stack_se.expect("receivers on the sheets");
        assert!(
            inside <= cssm::studies::stress::STACK_LIMIT_SE,
            "{name}: {inside} standard errors off on the sheets"
        );
        assert_eq!(
            (row.acne, row.leak, row.non_finite),
            (0.0, 0.0, 0),
            "{name}"
        );
    }
}

/// A floor lit 5 degrees above the horizon (tan 85 = 11: the plane's depth changes by 11
/// texels' worth per texel) neither self-shadows nor leaks under the box.
#[test]
fn grazing_light_neither_self_shadows_nor_leaks() {
    let cell = Cell {
        elevation_deg: 5.0,
        ..Cell::default()
    };
    let ctx = context();
    let row = run_cell(&ctx, &cell, &scratch("grazing"), "test", "grazing");
    assert!(row.error.is_none(), "{:?}", row.error);
    assert_eq!((row.acne, row.leak, row.non_finite), (0.0, 0.0, 0));
}

#[test]
fn extreme_t_and_alpha_give_finite_answers() {
    let ctx = context();
    for (t, alpha) in [
        (1e-40, 1.0),
        (1.0 - 1e-7, 1.0),
        (0.5, 1e-40),
        (0.5, 1.0 - 1e-7),
    ] {
        let cell = Cell {
            sheets: 4,
            sheet_material: Some((t, alpha)),
            ..Cell::default()
        };
        let row = run_cell(&ctx, &cell, &scratch("extreme"), "test", "extreme");
        assert!(row.error.is_none(), "t {t}, alpha {alpha}: {:?}", row.error);
        assert_eq!(row.non_finite, 0, "t {t}, alpha {alpha}");
        assert_eq!(row.acne, 0.0, "t {t}, alpha {alpha}");
    }
}

#[test]
fn probe_points_without_normals_take_the_surfaces_and_do_not_self_shadow() {
    // The analytic board under a sun 45 degrees off vertical: with the constant bias alone (no
    // normal) the open floor self-shadows in several of the 13 taps, as the first probe shows.
    let mut scene = load("scenes/analytic/analytic.toml");
    scene.light.kind = cssm::scene::LightKind::Directional {
        direction: Vec3::new(1.0, -1.0, 0.0).normalize(),
    };
    let reference = cssm::reference::Reference::new(&scene);
    let open: Vec<Vec3> = (0..6)
        .map(|k| Vec3::new(-8.0 + 3.0 * k as f32, 0.0, -5.0))
        .collect();
    let mut points: Vec<cssm::receivers::probe::ProbePoint> =
        open.iter().map(|&p| p.into()).collect();
    let (filled, missing) = cssm::receivers::probe::fill_normals(&reference, &mut points);
    assert_eq!((filled, missing), (open.len(), 0));
    for p in &points {
        let n = p.normal.unwrap();
        assert!((n - Vec3::Y).length() < 1e-4, "floor normal {n}");
    }
    let ctx = context();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let bare: Vec<cssm::receivers::probe::ProbePoint> = open.iter().map(|&p| p.into()).collect();
    let without = probe_points(&ctx, &scene, "cssm2", &options, &bare, 4);
    assert!(
        without.mean.iter().any(|m| m.x < 0.99),
        "the constant bias alone no longer self-shadows here: {:?}",
        without.mean
    );
    let r = probe_points(&ctx, &scene, "cssm2", &options, &points, 4);
    for (i, p) in open.iter().enumerate() {
        assert_eq!(r.mean[i], Vec3::ONE, "the open floor at {p} self-shadows");
    }
}
