//! `cssm bench` fills every column it reports (never a time asserted): per method a time and an
//! RMSE against the reference, the equal-time comparison with CSSM2 accumulated over the
//! frames the method's time buys, and the interleaved rounds behind its ratios with the A/A arm.

mod common;

use common::*;
use cssm::methods::MethodOptions;
use cssm::studies::bench::{bench_scene, ratio, BenchOptions, AA_SUFFIX, MAX_EQUAL_TIME_FRAMES};

#[test]
fn bench_reports_error_and_the_equal_time_comparison() {
    let ctx = context();
    let mut scene = load("scenes/analytic/analytic.toml");
    scene.image_size = (160, 90);
    let algos: Vec<String> = ["wil78", "cssm2", "deep"].map(String::from).to_vec();
    let progress = indicatif::ProgressBar::hidden();
    let records = bench_scene(
        &ctx,
        &scene,
        &algos,
        &[256],
        &MethodOptions::default(),
        &BenchOptions {
            reps: 3,
            warmup: 1,
            rmse_seeds: 2,
        },
        &progress,
    )
    .unwrap();
    // Every method, then the first measured again (the A/A arm), each over the same 3 rounds.
    assert_eq!(records.len(), 4);
    let by = |a: &str| records.iter().find(|r| r.algo == a).unwrap();
    let aa = by(&format!("wil78{AA_SUFFIX}"));
    assert!(
        aa.rmse.is_none() && aa.cssm2_equal_time_frames.is_none(),
        "{aa:?}"
    );
    for r in &records {
        assert_eq!(r.round_totals_ms.len(), 3, "{r:?}");
        assert!(r.round_totals_ms.iter().all(|&t| t > 0.0), "{r:?}");
    }
    // The ratio is the median of per-round ratios (not the ratio of the medians).
    let q = ratio(by("deep"), by("wil78")).unwrap();
    let per_round: Vec<f64> = (0..3)
        .map(|k| by("deep").round_totals_ms[k] / by("wil78").round_totals_ms[k])
        .collect();
    let mut sorted = per_round.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(q.median, sorted[1], "{per_round:?}");
    for r in records.iter().filter(|r| !r.algo.ends_with(AA_SUFFIX)) {
        assert!(r.total_ms > 0.0 && r.rmse.is_some(), "{r:?}");
        let frames = r.cssm2_equal_time_frames.expect("equal-time frames");
        assert!((1..=MAX_EQUAL_TIME_FRAMES).contains(&frames), "{r:?}");
        assert!(r.cssm2_equal_time_rmse.is_some(), "{r:?}");
    }
    // CSSM2 against itself: one frame, its own error.
    let cssm2 = by("cssm2");
    assert_eq!(cssm2.cssm2_equal_time_frames, Some(1));
    assert_eq!(cssm2.cssm2_equal_time_rmse, cssm2.rmse);
    // The exact method is below CSSM2's error; Williams 78 far above it (black glass).
    assert!(by("deep").rmse.unwrap() < cssm2.rmse.unwrap());
    assert!(by("wil78").rmse.unwrap() > 2.0 * cssm2.rmse.unwrap());
    // The table has the column, and every row a value in it but CSSM2's own.
    let table = cssm::studies::bench::table(&records);
    assert!(table.contains("cssm2 at equal time"), "{table}");
    assert!(
        table.contains("A/A (analytic.toml, 256^2): wil78 measured twice"),
        "{table}"
    );
    assert!(table.contains("vs wil78 (IQR)"), "{table}");
    let json = serde_json::to_value(by("deep")).unwrap();
    for key in [
        "scene",
        "algo",
        "resolution",
        "generate_ms",
        "apply_ms",
        "total_ms",
        "rmse",
        "cssm2_equal_time_rmse",
        "round_totals_ms",
    ] {
        assert!(json.get(key).is_some(), "--json lacks {key}: {json}");
    }
}
