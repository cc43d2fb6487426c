//! `cssm bench`: run time of each method against its error, the paper's Table 1 as ratios. Per
//! scene, shadow-map resolution and method: a warm-up frame, then the median over repetitions of
//! the generation time (the method's shadow passes) and the apply time (the camera passes that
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

/// Benchmarks `algos` on `scene` at each resolution; `progress` is ticked once per repetition.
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
        let mut points: Option<accuracy::Populations> = None;
        for algo in algos {
            progress.set_message(format!("{} {algo} {resolution}^2", short(scene)));
            let method = methods::create_for(algo, ctx, &s, &gpu_scene, &method_options)?;
            let pipelines = LitPipelines::new(ctx, &s, &gpu_scene, method.as_ref())?;
            let (mut generate, mut apply, mut total, mut wall) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut per_pass: Vec<(String, Vec<f64>)> = Vec::new();
            for k in 0..options.warmup + options.reps {
                let start = std::time::Instant::now();
                let frame = camera::render_with(ctx, &s, &gpu_scene, method.as_ref(), &pipelines)?;
                let wall_ms = start.elapsed().as_secs_f64() * 1e3;
                if k < options.warmup {
                    continue;
                }
                for (j, (name, ms)) in frame.timings.iter().enumerate() {
                    if per_pass.len() <= j {
                        per_pass.push((name.clone(), Vec::new()));
                    }
                    per_pass[j].1.push(*ms);
                }
                let (g, a): (Vec<_>, Vec<_>) = frame
                    .timings
                    .iter()
                    .partition(|(n, _)| !n.starts_with("camera"));
                let (g, a) = (
                    g.iter().map(|(_, ms)| ms).sum::<f64>(),
                    a.iter().map(|(_, ms)| ms).sum::<f64>(),
                );
                generate.push(g);
                apply.push(a);
                total.push(g + a);
                wall.push(wall_ms);
                progress.inc(1);
            }
            let rmse = match &reference {
                Some(reference) => {
                    if points.is_none() {
                        points = Some(accuracy::Populations::find(ctx, &s, &gpu_scene, reference)?);
                    }
                    let record = accuracy::evaluate(
                        ctx,
                        &s,
                        &gpu_scene,
                        method.as_ref(),
                        points.as_ref().unwrap(),
                        options.rmse_seeds,
                    )?;
                    Some(record)
                }
                None => None,
            };
            let (rmse, rmse_opaque, rmse_translucent) = match &rmse {
                Some(r) => (Some(r.rmse), Some(r.rmse_opaque), r.rmse_translucent),
                None => (None, None, None),
            };
            out.push(BenchRecord {
                scene: scene.source.display().to_string(),
                algo: algo.clone(),
                resolution,
                generate_ms: median(generate),
                apply_ms: median(apply),
                total_ms: median(total),
                wall_ms: median(wall),
                rmse,
                rmse_opaque,
                rmse_translucent,
                passes: per_pass.into_iter().map(|(n, v)| (n, median(v))).collect(),
                cssm2_equal_time_frames: None,
                cssm2_equal_time_rmse: None,
                chosen: method.choice().map(|c| c.chosen.to_string()),
                reason: method.choice().map(|c| c.reason.clone()),
            });
        }
        if let (Some(points), Some(_)) = (&points, &reference) {
            let rows = out.len() - algos.len()..out.len();
            equal_time(
                ctx,
                &s,
                &gpu_scene,
                &method_options,
                points,
                options.rmse_seeds,
                &mut out[rows],
            )?;
        }
    }
    Ok(out)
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
    for r in rows.iter_mut().filter(|r| r.rmse.is_some()) {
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

/// The records as markdown: per scene and resolution, each method with its ratios to Wil78 and,
/// for CSSM1, to CSSM2, measured in this run.
pub fn table(records: &[BenchRecord]) -> String {
    let mut out = String::from(
        "| scene | map | method | generate ms | apply ms | total ms | vs wil78 | cssm1 / cssm2 | wall ms | RMSE | cssm2 at equal time |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in records {
        let same = |algo: &str| {
            records
                .iter()
                .find(|o| o.scene == r.scene && o.resolution == r.resolution && o.algo == algo)
        };
        let vs_wil = same("wil78")
            .map(|w| format!("{:.2}", r.total_ms / w.total_ms))
            .unwrap_or_else(|| "-".into());
        let vs_cssm2 = match (r.algo.as_str(), same("cssm2")) {
            ("cssm1", Some(c)) => format!("{:.2}", r.total_ms / c.total_ms),
            _ => "-".into(),
        };
        let scene = std::path::Path::new(&r.scene)
            .file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        let equal_time = match (r.cssm2_equal_time_frames, r.cssm2_equal_time_rmse) {
            (Some(n), Some(e)) if r.algo != "cssm2" => {
                format!("{e:.4} ({n} frame{})", if n == 1 { "" } else { "s" })
            }
            _ => "-".into(),
        };
        out.push_str(&format!(
            "| {scene} | {}^2 | {} | {:.2} | {:.2} | {:.2} | {vs_wil} | {vs_cssm2} | {:.1} | {} | {equal_time} |\n",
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
