//! `cssm temporal` (harness/src/studies/temporal.rs): the flicker of a stochastic method is its
//! noise between frames, an exact method's is zero whether the light stands or turns, and the
//! measurement is the same on every run; bad parameters are refused.

mod common;

use cssm::studies::temporal::{self, TemporalRecord};

fn run(frames: u32, orbit_deg: f32) -> anyhow::Result<Vec<TemporalRecord>> {
    let ctx = common::context();
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (240, 135);
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let algos = ["cssm2".to_string(), "deep".to_string()];
    temporal::measure(&ctx, &scene, &algos, &options, frames, orbit_deg, &|_| {})
}

#[test]
fn a_still_light_flickers_only_by_the_stochastic_methods_noise() {
    let r = run(4, 0.0).unwrap();
    let (cssm2, deep) = (&r[0], &r[1]);
    assert_eq!(cssm2.reference_change, 0.0, "{cssm2:?}");
    // A new seed per frame redraws CSSM2's stochastic decisions; the deep map has none.
    assert!(cssm2.flicker > 0.005, "{cssm2:?}");
    assert!(deep.flicker.abs() < 1e-6, "{deep:?}");
    assert!(cssm2.lag.is_none(), "nothing changed, nothing lags");
}

#[test]
fn a_turning_light_changes_the_reference_and_the_exact_method_follows_it() {
    let r = run(6, 10.0).unwrap();
    let (cssm2, deep) = (&r[0], &r[1]);
    assert!(deep.reference_change > 1e-3, "the light moved: {deep:?}");
    // The deep map changes as much as the reference does (its error is the map's resolution).
    assert!(deep.flicker.abs() < 0.1 * deep.reference_change, "{deep:?}");
    assert!(
        cssm2.flicker > 5.0 * deep.flicker.abs(),
        "{cssm2:?} against {deep:?}"
    );
    assert!(deep.lag.is_some() && cssm2.lag.is_some());
    // The same frames give the same numbers.
    let again = run(6, 10.0).unwrap();
    assert_eq!(again[0].flicker, cssm2.flicker);
    assert_eq!(again[1].rmse, deep.rmse);
}

#[test]
fn too_few_frames_and_angles_that_are_not_numbers_are_refused() {
    let e = run(1, 10.0).unwrap_err().to_string();
    assert!(e.contains("--frames 1") && e.contains("at least 2"), "{e}");
    let e = run(4, f32::NAN).unwrap_err().to_string();
    assert!(e.contains("--orbit-deg") && e.contains("finite"), "{e}");
}
