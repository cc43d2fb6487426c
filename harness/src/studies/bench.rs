//! `cssm bench`: run time of each method against its error, the paper's Table 1 as ratios. Per
//! scene and shadow-map resolution, every method's frames interleaved round by round (the order
//! rotated per round, an A/A arm beside them: `bench_scene`): a warm-up round, then the median
//! over rounds of the generation time (the method's shadow passes) and the apply time (the camera passes that
//! light the image through its lookup), separately, from GPU timestamp queries, plus the wall
//! clock of the whole frame; and the method's RMSE against the exact reference (accuracy.rs),
//! beside CSSM2's RMSE at the same run time (CSSM2 accumulated over the frames that time buys).
//! Benchmarks are not tests: nothing here asserts a time.

use anyhow::Result;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::receivers::camera::{self, LitPipelines};
use crate::receivers::shading_points::BufferPipelines;
use crate::scene::Scene;
use crate::studies::accuracy;

/// One row of `cssm bench` (and its `--json` record).
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchRecord {
    pub scene: String,
    pub algo: String,
    pub resolution: u32,
    pub generate_ms: f64,
    pub apply_ms: f64,
    pub total_ms: f64,
    pub wall_ms: f64,
    /// Generate + apply of each timed round, in round order (the rounds interleave every method
    /// of the run, so two records' k-th entries were measured side by side: `ratio`).
    pub round_totals_ms: Vec<f64>,
    /// RMSE of the visibility against the reference over both populations of shading points
    /// (None when not measured), and over each (`accuracy::AccuracyRecord`).
    pub rmse: Option<f64>,
    pub rmse_opaque: Option<f64>,
    pub rmse_translucent: Option<f64>,
    /// Every pass of the frame (generation, then camera) with its median milliseconds.
    pub passes: Vec<(String, f64)>,
    /// Equal run time: the frames of CSSM2 this method's total time buys (its total over
    /// CSSM2's, rounded, at least 1), and CSSM2's RMSE averaged over that many seeds (a history
    /// buffer's accumulation). None without CSSM2 or the RMSE in the run.
    pub cssm2_equal_time_frames: Option<u32>,
    pub cssm2_equal_time_rmse: Option<f64>,
    /// `--algo auto`: the method it chose, and why (None for the other methods).
    pub chosen: Option<String>,
    pub reason: Option<String>,
}

/// At most this many accumulated CSSM2 frames stand in for a slower method.
pub const MAX_EQUAL_TIME_FRAMES: u32 = 32;

pub struct BenchOptions {
    pub reps: u32,
    pub warmup: u32,
    /// Seeds for the RMSE (0: skip it).
    pub rmse_seeds: u32,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Benchmarks `algos` on `scene` at each resolution; `progress` is ticked once per frame.
///
/// The methods' frames are interleaved: every method is built first, then each round renders one
/// frame of every method, the order rotated by one per round, so drift and order (a busy machine,
/// a cooling one, caches warmed by the method before) fall on every method alike instead of on
/// whichever ran last. The first method is measured twice, as an A/A arm (`<algo> (A/A)`), whose
/// ratio to it reads 1 within its spread when nothing but noise separates two arms. Each ratio
/// is taken per round (both frames from the same round) and reported as the median over rounds
/// with its interquartile range (`ratio`). References and RMSEs run after every timed frame.
/// The rotation keeps the cyclic order, so each arm always follows the same arm, and the A/A arm
/// runs just before its twin: it sees less drift than two arms farther apart, so its spread is a
/// lower bound on the noise (a shuffled or Latin-square order per round would spread both).
pub fn bench_scene(
    ctx: &GpuContext,
    scene: &Scene,
    algos: &[String],
    resolutions: &[u32],
    base: &MethodOptions,
    options: &BenchOptions,
    progress: &indicatif::ProgressBar,
) -> Result<Vec<BenchRecord>> {
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let reference = (options.rmse_seeds > 0).then(|| crate::reference::Reference::new(scene));
    let mut out = Vec::new();
    for &resolution in resolutions {
        let mut s = scene.clone();
        s.shadow_map_size = resolution;
        let method_options = MethodOptions {
            shadow_map_size: resolution,
            ..base.clone()
        };
        // Arms: every method, then the first again (the A/A arm).
        let mut arms = Vec::new();
        for (k, algo) in algos.iter().chain(algos.first()).enumerate() {
            progress.set_message(format!("{} {algo} {resolution}^2: building", short(scene)));
            let method = methods::create_for(algo, ctx, &s, &gpu_scene, &method_options)?;
            let pipelines = LitPipelines::new(ctx, &s, &gpu_scene, method.as_ref())?;
            arms.push(Arm {
                label: if k == algos.len() {
                    format!("{algo}{AA_SUFFIX}")
                } else {
                    algo.clone()
                },
                method,
                pipelines,
                timings: Timings::default(),
            });
        }
        progress.set_message(format!(
            "{} {resolution}^2: interleaved rounds",
            short(scene)
        ));
        for round in 0..options.warmup + options.reps {
            let n = arms.len();
            for i in 0..n {
                let arm = &mut arms[(i + round as usize) % n];
                let start = std::time::Instant::now();
                let frame =
                    camera::render_with(ctx, &s, &gpu_scene, arm.method.as_ref(), &arm.pipelines)?;
                let wall_ms = start.elapsed().as_secs_f64() * 1e3;
                if round >= options.warmup {
                    arm.timings.push(&frame.timings, wall_ms);
                }
                progress.inc(1);
            }
        }
        let mut points: Option<accuracy::Populations> = None;
        let first = out.len();
        for arm in arms {
            let is_aa = arm.label.ends_with(AA_SUFFIX);
            let rmse = match (&reference, is_aa) {
                (Some(reference), false) => {
                    progress.set_message(format!("{} {}: error", short(scene), arm.label));
                    if points.is_none() {
                        points = Some(accuracy::Populations::find(ctx, &s, &gpu_scene, reference)?);
                    }
                    Some(accuracy::evaluate(
                        ctx,
                        &s,
                        &gpu_scene,
                        arm.method.as_ref(),
                        points.as_ref().unwrap(),
                        options.rmse_seeds,
                    )?)
                }
                _ => None,
            };
            let (rmse, rmse_opaque, rmse_translucent) = match &rmse {
                Some(r) => (Some(r.rmse), Some(r.rmse_opaque), r.rmse_translucent),
                None => (None, None, None),
            };
            let t = arm.timings;
            out.push(BenchRecord {
                scene: scene.source.display().to_string(),
                algo: arm.label,
                resolution,
                generate_ms: median(t.generate),
                apply_ms: median(t.apply),
                total_ms: median(t.total.clone()),
                wall_ms: median(t.wall),
                round_totals_ms: t.total,
                rmse,
                rmse_opaque,
                rmse_translucent,
                passes: t
                    .per_pass
                    .into_iter()
                    .map(|(n, v)| (n, median(v)))
                    .collect(),
                cssm2_equal_time_frames: None,
                cssm2_equal_time_rmse: None,
                chosen: arm.method.choice().map(|c| c.chosen.to_string()),
                reason: arm.method.choice().map(|c| c.reason.clone()),
            });
        }
        if let (Some(points), Some(_)) = (&points, &reference) {
            equal_time(
                ctx,
                &s,
                &gpu_scene,
                &method_options,
                points,
                options.rmse_seeds,
                &mut out[first..],
            )?;
        }
    }
    Ok(out)
}

/// The label suffix of the A/A arm (the first method measured a second time).
pub const AA_SUFFIX: &str = " (A/A)";

/// One method under test in the interleaved rounds.
struct Arm {
    label: String,
    method: Box<dyn crate::methods::ShadowMethod>,
    pipelines: LitPipelines,
    timings: Timings,
}

/// Per timed round: generation, apply, their sum, the wall clock, and every pass.
#[derive(Default)]
struct Timings {
    generate: Vec<f64>,
    apply: Vec<f64>,
    total: Vec<f64>,
    wall: Vec<f64>,
    per_pass: Vec<(String, Vec<f64>)>,
}

impl Timings {
    fn push(&mut self, timings: &[(String, f64)], wall_ms: f64) {
        for (j, (name, ms)) in timings.iter().enumerate() {
            if self.per_pass.len() <= j {
                self.per_pass.push((name.clone(), Vec::new()));
            }
            self.per_pass[j].1.push(*ms);
        }
        let (g, a): (Vec<_>, Vec<_>) = timings.iter().partition(|(n, _)| !n.starts_with("camera"));
        let (g, a) = (
            g.iter().map(|(_, ms)| ms).sum::<f64>(),
            a.iter().map(|(_, ms)| ms).sum::<f64>(),
        );
        self.generate.push(g);
        self.apply.push(a);
        self.total.push(g + a);
        self.wall.push(wall_ms);
    }
}

/// A ratio of two arms measured in the same rounds: the median over rounds of the per-round
/// ratio, with the 25th and 75th percentiles (linear interpolation).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Ratio {
    pub median: f64,
    pub q1: f64,
    pub q3: f64,
}

/// `a`'s totals over `b`'s, round by round; None when they were not measured in the same rounds.
pub fn ratio(a: &BenchRecord, b: &BenchRecord) -> Option<Ratio> {
    let n = a.round_totals_ms.len();
    if n == 0 || n != b.round_totals_ms.len() {
        return None;
    }
    let mut r: Vec<f64> = a
        .round_totals_ms
        .iter()
        .zip(&b.round_totals_ms)
        .map(|(x, y)| x / y)
        .collect();
    r.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (n - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        r[lo] + (r[hi] - r[lo]) * (x - lo as f64)
    };
    Some(Ratio {
        median: q(0.5),
        q1: q(0.25),
        q3: q(0.75),
    })
}

/// Fills each row's equal-time comparison with CSSM2 (issue 9's target: at equal run time,
/// CSSM2's error no worse than any other method correct for the scene): CSSM2 accumulated over
/// the frames the row's time buys.
fn equal_time(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    options: &MethodOptions,
    points: &accuracy::Populations,
    samples: u32,
    rows: &mut [BenchRecord],
) -> Result<()> {
    let Some(cssm2) = rows.iter().find(|r| r.algo == "cssm2").cloned() else {
        return Ok(());
    };
    let method = methods::create("cssm2", ctx, gpu_scene, options)?;
    let pipelines = BufferPipelines::new(ctx, gpu_scene, method.as_ref())?;
    for r in rows
        .iter_mut()
        .filter(|r| r.rmse.is_some() && !r.algo.ends_with(AA_SUFFIX))
    {
        let frames = ((r.total_ms / cssm2.total_ms).round() as u32).clamp(1, MAX_EQUAL_TIME_FRAMES);
        let rmse = if frames == 1 {
            cssm2.rmse
        } else {
            let (rmse, _, _) = accuracy::accumulate_populations(
                ctx,
                scene,
                gpu_scene,
                method.as_ref(),
                &pipelines,
                points,
                samples,
                frames,
            )?;
            Some(rmse)
        };
        r.cssm2_equal_time_frames = Some(frames);
        r.cssm2_equal_time_rmse = rmse;
    }
    Ok(())
}

fn short(scene: &Scene) -> String {
    scene
        .source
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// The records as markdown: per scene and resolution, each method with its ratio to the
/// baseline (Wil78 where measured, else the first method) and, for CSSM1, to CSSM2, each the
/// median of per-round ratios with its interquartile range; then one A/A line per scene and
/// resolution (the first method against its second, interleaved, measurement).
pub fn table(records: &[BenchRecord]) -> String {
    let baseline_of = |r: &BenchRecord| -> Option<&BenchRecord> {
        let group = || {
            records
                .iter()
                .filter(move |o| o.scene == r.scene && o.resolution == r.resolution)
        };
        group()
            .find(|o| o.algo == "wil78")
            .or_else(|| group().find(|o| !o.algo.ends_with(AA_SUFFIX)))
    };
    let base_name = records
        .first()
        .and_then(&baseline_of)
        .map(|b| b.algo.clone())
        .unwrap_or_else(|| "wil78".into());
    let mut out = format!(
        "| scene | map | method | generate ms | apply ms | total ms | vs {base_name} (IQR) | cssm1 / cssm2 | wall ms | RMSE | cssm2 at equal time |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let shown = |r: Option<Ratio>| match r {
        Some(r) => format!("{:.2} ({:.2}-{:.2})", r.median, r.q1, r.q3),
        None => "-".into(),
    };
    let mut aa_lines = Vec::new();
    for r in records {
        let same = |algo: &str| {
            records
                .iter()
                .find(|o| o.scene == r.scene && o.resolution == r.resolution && o.algo == algo)
        };
        let scene = std::path::Path::new(&r.scene)
            .file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        if let Some(twin) = r.algo.strip_suffix(AA_SUFFIX) {
            if let Some(first) = same(twin) {
                aa_lines.push(format!(
                    "A/A ({scene}, {}^2): {twin} measured twice, interleaved: {}; a ratio inside this spread is noise.",
                    r.resolution,
                    shown(ratio(r, first))
                ));
            }
            continue;
        }
        let vs_base = baseline_of(r)
            .map(|b| shown(ratio(r, b)))
            .unwrap_or_else(|| "-".into());
        let vs_cssm2 = match (r.algo.as_str(), same("cssm2")) {
            ("cssm1", Some(c)) => shown(ratio(r, c)),
            _ => "-".into(),
        };
        let equal_time = match (r.cssm2_equal_time_frames, r.cssm2_equal_time_rmse) {
            (Some(n), Some(e)) if r.algo != "cssm2" => {
                format!("{e:.4} ({n} frame{})", if n == 1 { "" } else { "s" })
            }
            _ => "-".into(),
        };
        out.push_str(&format!(
            "| {scene} | {}^2 | {} | {:.2} | {:.2} | {:.2} | {vs_base} | {vs_cssm2} | {:.1} | {} | {equal_time} |\n",
            r.resolution,
            match &r.chosen {
                Some(c) => format!("auto: {c}"),
                None => r.algo.clone(),
            },
            r.generate_ms,
            r.apply_ms,
            r.total_ms,
            r.wall_ms,
            r.rmse.map(|e| format!("{e:.4}")).unwrap_or_else(|| "-".into())
        ));
    }
    if !aa_lines.is_empty() {
        out.push('\n');
        for l in aa_lines {
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}

/// The run-time-against-error chart: every record as a point (time, RMSE), one colour per scene,
/// and each scene's Pareto front (no other point of the scene is both faster and more accurate).
pub fn plot(records: &[BenchRecord], note: &str) -> crate::plot::Chart {
    use crate::plot::{Axis, Chart, Series, Style, PALETTE};
    let mut scenes: Vec<&str> = records.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let mut series = Vec::new();
    for (k, scene) in scenes.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let points: Vec<(f64, f64, &str)> = records
            .iter()
            .filter(|r| r.scene == *scene)
            .filter_map(|r| r.rmse.map(|e| (r.total_ms, e, r.algo.as_str())))
            .collect();
        let name = std::path::Path::new(scene)
            .file_stem()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        let mut dots = Series::new(
            &name,
            color,
            Style::Points,
            points.iter().map(|p| (p.0, p.1)).collect(),
        );
        dots.point_labels = points.iter().map(|p| p.2.to_string()).collect();
        series.push(dots);
        let mut front: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| {
                !points
                    .iter()
                    .any(|q| q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
            })
            .map(|p| (p.0, p.1))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series::new(
            &format!("{name}: Pareto front"),
            color,
            Style::Dashed,
            front,
        ));
    }
    Chart {
        title: "Run time against error".into(),
        note: note.into(),
        x: Axis::log("frame GPU time, ms (generate + apply)"),
        y: Axis::log("RMSE of the visibility against the reference"),
        series,
    }
}
