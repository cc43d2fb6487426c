//! `cssm temporal` (harness/src/studies/temporal.rs): the flicker of a stochastic method is its
//! noise between frames, an exact method's is zero whether the light stands or turns, and the
//! measurement is the same on every run; bad parameters are refused.

mod common;

use cssm::studies::temporal::{self, History, TemporalRecord};

fn run(frames: u32, orbit_deg: f32) -> anyhow::Result<Vec<TemporalRecord>> {
    let ctx = common::context();
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (240, 135);
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let algos = ["cssm2".to_string(), "deep".to_string()];
    temporal::measure(
        &ctx,
        &scene,
        &algos,
        &options,
        &temporal::Motion {
            frames,
            orbit_deg,
            histories: &[History::None],
            blend: 0.1,
        },
        &|_| {},
    )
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
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    for blend in [0.0, 1.5, f32::NAN] {
        let e = temporal::measure(
            &ctx,
            &scene,
            &["cssm2".to_string()],
            &Default::default(),
            &temporal::Motion {
                frames: 4,
                orbit_deg: 0.0,
                histories: &[History::Reproject],
                blend,
            },
            &|_| {},
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("--blend"), "{e}");
    }
}

#[test]
fn the_kits_history_lowers_a_still_lights_flicker_and_error() {
    let ctx = common::context();
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (240, 135);
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let r = temporal::measure(
        &ctx,
        &scene,
        &["cssm2".to_string()],
        &options,
        &temporal::Motion {
            frames: 16,
            orbit_deg: 0.0,
            histories: &[History::None, History::Reproject],
            blend: 0.1,
        },
        &|_| {},
    )
    .unwrap();
    let (none, history) = (&r[0], &r[1]);
    assert_eq!(
        (none.history, history.history),
        (History::None, History::Reproject)
    );
    // An exponential average of weight 0.1 keeps about a tenth of a frame's noise per frame:
    // issue 19's target is at most 0.3 of the flicker without history.
    assert!(
        history.flicker < 0.3 * none.flicker,
        "{history:?} against {none:?}"
    );
    // The error falls less: most of CSSM2's is its filter's blur, which no history removes.
    assert!(history.rmse < none.rmse, "{history:?} against {none:?}");
}
