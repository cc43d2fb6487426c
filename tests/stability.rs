//! Issue 10's invariants over a small sweep (the full one is `cssm stress`, docs/stability.md):
//! no NaN or infinity, directly lit receivers get exactly 1, receivers behind an opaque box 0,
//! the floor under a stack of coloured sheets its exact product (all three colour formats), the
//! same answers with the scene moved 1e5 from the origin, and `probe` points without normals
//! taking the surface's normal so a floor lit at 45 degrees does not self-shadow.

mod common;

use common::*;
use cssm::stress::{run_cell, Cell};
use glam::Vec3;

fn scratch(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("stability")
        .join(name)
}

fn assert_safe_outside_the_stack(cell: &Cell, name: &str) -> cssm::stress::Row {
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
        under <= cssm::stress::STACK_LIMIT_SE,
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
    let mut points: Vec<cssm::probe::ProbePoint> = open.iter().map(|&p| p.into()).collect();
    let (filled, missing) = cssm::probe::fill_normals(&reference, &mut points);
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
    let bare: Vec<cssm::probe::ProbePoint> = open.iter().map(|&p| p.into()).collect();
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
