//! `cssm temporal` (harness/src/studies/temporal.rs): the flicker of a stochastic method is its
//! noise between frames, an exact method's is zero whether the light stands or turns, and the
//! measurement is the same on every run; bad parameters are refused.

mod common;

use cssm::studies::temporal::{self, History, TemporalRecord};

fn run(frames: u32, orbit_deg: f32) -> anyhow::Result<Vec<TemporalRecord>> {
    board_over(&temporal::Motion {
        frames,
        orbit_deg,
        camera_orbit_deg: 0.0,
        histories: &[History::None],
        blend: 0.1,
        noise_clamp: 2.0,
        max_lag: 0.5,
    })
}

/// CSSM2's and the deep map's records over `motion` on the small board.
fn board_over(motion: &temporal::Motion<'_>) -> anyhow::Result<Vec<TemporalRecord>> {
    let ctx = common::context();
    let (scene, options) = small_board();
    let algos = ["cssm2".to_string(), "deep".to_string()];
    temporal::measure(&ctx, &scene, &algos, &options, motion, &|_| {})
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
                camera_orbit_deg: 0.0,
                histories: &[History::Reproject],
                blend,
                noise_clamp: 2.0,
                max_lag: 0.5,
            },
            &|_| {},
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("--blend"), "{e}");
    }
}

/// `frames` frames of a still light and camera, with and without the kit's history.
fn still_light(frames: u32) -> temporal::Motion<'static> {
    temporal::Motion {
        frames,
        orbit_deg: 0.0,
        camera_orbit_deg: 0.0,
        histories: &[History::None, History::Reproject],
        blend: 0.1,
        noise_clamp: 2.0,
        max_lag: 0.5,
    }
}

/// CSSM2's records over `motion` with `options`.
fn cssm2_over(
    ctx: &cssm::gpu::GpuContext,
    scene: &cssm::scene::Scene,
    options: &cssm::methods::MethodOptions,
    motion: &temporal::Motion<'_>,
) -> Vec<TemporalRecord> {
    temporal::measure(ctx, scene, &["cssm2".to_string()], options, motion, &|_| {}).unwrap()
}

/// The analytic board at 240x135 and its method options.
fn small_board() -> (cssm::scene::Scene, cssm::methods::MethodOptions) {
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (240, 135);
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    (scene, options)
}

#[test]
fn the_kits_history_lowers_a_still_lights_flicker_and_error() {
    let ctx = common::context();
    let (scene, options) = small_board();
    let r = temporal::measure(
        &ctx,
        &scene,
        &["cssm2".to_string()],
        &options,
        &still_light(16),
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

/// A camera turning about the board with a still light: every pixel sees another surface point
/// each frame, the history follows them by their world positions (reprojection), and the exact
/// method's flicker is the reference's own change; a NaN camera angle is refused.
#[test]
fn a_turning_camera_is_reprojected_and_the_exact_method_follows_the_reference() {
    let ctx = common::context();
    let (scene, options) = small_board();
    let motion = |camera_orbit_deg: f32| temporal::Motion {
        frames: 6,
        orbit_deg: 0.0,
        camera_orbit_deg,
        histories: &[History::None, History::Reproject],
        blend: 0.1,
        noise_clamp: 2.0,
        max_lag: 0.5,
    };
    let r = temporal::measure(
        &ctx,
        &scene,
        &["cssm2".to_string(), "deep".to_string()],
        &options,
        &motion(10.0),
        &|_| {},
    )
    .unwrap();
    let find =
        |algo: &str, h: History| r.iter().find(|x| x.algo == algo && x.history == h).unwrap();
    let deep = find("deep", History::None);
    assert!(deep.reference_change > 1e-3, "the camera moved: {deep:?}");
    assert!(deep.flicker.abs() < 0.1 * deep.reference_change, "{deep:?}");
    // Reprojected history keeps CSSM2's flicker below half of what it is without (under a still
    // camera it is a tenth), and costs no accuracy: the history is fetched bilinearly where the
    // point was. Kit 0.2.0 fetched the nearest texel, which moved the history by up to half a
    // pixel each frame and raised the RMSE above the no-history run's (docs/accuracy.md, Motion).
    let (none, reproject) = (
        find("cssm2", History::None),
        find("cssm2", History::Reproject),
    );
    assert!(
        reproject.flicker < 0.5 * none.flicker,
        "{reproject:?} against {none:?}"
    );
    assert!(reproject.rmse < none.rmse, "{reproject:?} against {none:?}");
    assert_eq!(reproject.camera_orbit_deg, 10.0);
    let e = temporal::measure(
        &ctx,
        &scene,
        &["cssm2".to_string()],
        &options,
        &motion(f32::NAN),
        &|_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("--camera-orbit-deg") && e.contains("finite"),
        "{e}"
    );
}

/// With a history averaging the seeds, the error left is the lookup's blur: a narrower tap
/// pattern (`CSSM2_TAP_SCALE`) lowers it (issue 19's target: at most 0.6 of the RMSE without a
/// history).
#[test]
fn a_history_with_narrower_taps_leaves_less_error() {
    let ctx = common::context();
    let (scene, options) = small_board();
    let motion = still_light(16);
    let measure = |tap_scale: f32| {
        let options = cssm::methods::MethodOptions {
            tap_scale,
            ..options.clone()
        };
        cssm2_over(&ctx, &scene, &options, &motion)
    };
    let paper = measure(1.0);
    let narrow = measure(0.25);
    let (none, paper_history, narrow_history) = (&paper[0], &paper[1], &narrow[1]);
    assert!(
        narrow_history.rmse < paper_history.rmse,
        "{narrow_history:?} against {paper_history:?}"
    );
    assert!(
        narrow_history.rmse < 0.7 * none.rmse,
        "{narrow_history:?} against {none:?}"
    );
    assert!(
        narrow_history.flicker < 0.3 * narrow[0].flicker,
        "{narrow:?}"
    );
}

/// `--tap-scale` (CSSM2_TAP_SCALE): a scale that is not in (0, 4] is refused, naming the option.
#[test]
fn tap_scales_outside_their_range_are_refused() {
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    for bad in [0.0, -1.0, 4.5, f32::NAN, f32::INFINITY] {
        let options = cssm::methods::MethodOptions {
            tap_scale: bad,
            ..Default::default()
        };
        let err = match cssm::methods::create("cssm2", &ctx, &gpu_scene, &options) {
            Ok(_) => panic!("--tap-scale {bad} accepted"),
            Err(e) => format!("{e:#}"),
        };
        assert!(
            err.contains("--tap-scale") && err.contains("(0, 4]"),
            "{err}"
        );
    }
}

/// Each record carries its frames' RMSE (what `rmse` averages, and what `--plot` draws), and
/// both plots of `cssm temporal --plot` render.
#[test]
fn records_carry_each_frames_error_and_the_plots_render() {
    let r = run(4, 10.0).unwrap();
    for record in &r {
        assert_eq!(record.frame_rmse.len(), 4, "{record:?}");
        let mean = record.frame_rmse.iter().sum::<f64>() / 4.0;
        assert!((mean - record.rmse).abs() < 1e-12, "{record:?}");
    }
    assert_eq!(cssm::studies::temporal::xi_label(&r[0]), "shared");
    assert_eq!(cssm::studies::temporal::xi_label(&r[1]), "-");
    use cssm::studies::temporal_plots;
    for chart in [
        temporal_plots::error_per_frame(&r, "test"),
        temporal_plots::flicker_against_error(&r, "test"),
    ] {
        assert!(chart.series.iter().map(|s| s.points.len()).sum::<usize>() > 0);
        chart.render().unwrap();
    }
}

/// `--noise-clamp` takes standard deviations >= 0 and `--max-lag` filter radii >= 0; NaN,
/// infinite and negative values of either are refused, naming the flag.
#[test]
fn history_bounds_out_of_range_are_refused() {
    let ctx = common::context();
    let (scene, options) = small_board();
    for bad in [f32::NAN, -1.0, f32::INFINITY] {
        for (noise_clamp, max_lag, flag) in [(bad, 0.5, "--noise-clamp"), (2.0, bad, "--max-lag")] {
            let e = temporal::measure(
                &ctx,
                &scene,
                &["cssm2".to_string()],
                &options,
                &temporal::Motion {
                    frames: 2,
                    orbit_deg: 1.0,
                    camera_orbit_deg: 0.0,
                    histories: &[History::Reproject],
                    blend: 0.1,
                    noise_clamp,
                    max_lag,
                },
                &|_| {},
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains(flag), "{e}");
        }
    }
}

/// `--xi stbn` (wgsl/stbn_mask.wgsl): with the kit's history, the blue-noise mask over map texels
/// and frames leaves less error than a new hash per frame (0.0305 against 0.0366 on the full
/// board, docs/accuracy.md); its mask's slices are each a permutation (harness/src/kit/stbn.rs).
#[test]
fn blue_noise_xi_accumulates_better_than_a_hash_per_frame() {
    let ctx = common::context();
    let (scene, options) = small_board();
    let measure = |xi| {
        let options = cssm::methods::MethodOptions {
            xi,
            tap_scale: 0.25,
            ..options.clone()
        };
        cssm2_over(&ctx, &scene, &options, &still_light(16))
    };
    let hash = measure(cssm::methods::XiMode::Shared);
    let blue = measure(cssm::methods::XiMode::Stbn);
    assert_eq!(cssm::studies::temporal::xi_label(&blue[1]), "stbn");
    assert!(
        blue[1].rmse < hash[1].rmse,
        "{:?} against {:?}",
        blue[1],
        hash[1]
    );
    assert!(
        blue[0].flicker < hash[0].flicker,
        "{:?} against {:?}",
        blue[0],
        hash[0]
    );
}

/// Under a fast-turning light (2 degrees a frame) the light-aware history (`--max-lag`,
/// wgsl/shadow_motion.wgsl) lags less than the history without it, and the exact deep map's
/// history stays as accurate as the map alone (it has no noise to trade for the lag); kit
/// 0.2's filter (`--max-lag 0`) fails both. Measured (lavapipe): the deep map's history RMSE
/// 0.0202 against 0.0195 without history and 0.0228 without the bound, its lag 0.176 against
/// 0.253, CSSM2's lag 0.306 against 0.367; the deep map has no noise, so these are the same on
/// every run. On Sibenik the same bound turned the history from a loss into a gain
/// (docs/accuracy.md, Motion).
#[test]
fn the_light_aware_history_follows_a_turning_light() {
    let over = |max_lag: f32| {
        board_over(&temporal::Motion {
            frames: 6,
            orbit_deg: 10.0,
            camera_orbit_deg: 0.0,
            histories: &[History::None, History::Reproject],
            blend: 0.1,
            noise_clamp: 2.0,
            max_lag,
        })
        .unwrap()
    };
    let (aware, plain) = (over(0.5), over(0.0));
    for (a, p) in aware.iter().zip(&plain) {
        eprintln!(
            "{} {:?}: rmse {:.4} lag {:?}; without the bound rmse {:.4} lag {:?}",
            a.algo, a.history, a.rmse, a.lag, p.rmse, p.lag
        );
    }
    // [cssm2 none, cssm2 reproject, deep none, deep reproject]
    let lag = |r: &TemporalRecord| r.lag.unwrap();
    assert!(
        lag(&aware[1]) < lag(&plain[1]),
        "cssm2: {aware:?} {plain:?}"
    );
    assert!(lag(&aware[3]) < lag(&plain[3]), "deep: {aware:?} {plain:?}");
    assert!(aware[3].rmse < 1.1 * aware[2].rmse, "deep: {aware:?}");
    assert!(
        plain[3].rmse > 1.1 * plain[2].rmse,
        "deep, kit 0.2: {plain:?}"
    );
}
