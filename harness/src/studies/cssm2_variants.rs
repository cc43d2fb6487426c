//! `cssm measure jitter | variants | temporal`: the accuracy studies of docs/accuracy.md, each
//! against the exact reference (a CPU ray cast) at the camera's lit shading points.
//!
//! - `jitter`: eq. 4's numerator read in texels, in texture coordinates, or no jitter, on a
//!   magnified view (a 256^2 map: several pixels per texel) and a minified one (a 2048^2 map, a
//!   quarter-size image): error, noise and blockiness (how often horizontal neighbours with
//!   partial visibility get bit-identical values: neighbours that read the same texels).
//! - `variants`: the paper's CSSM2 against the bilinear filter and the shared xi, and the paper's
//!   filter averaged over as many frames as the bilinear filter's time buys (equal run time).
//! - `temporal`: a new seed per frame and an exponential average (alpha 0.1 and 0.25) against the
//!   running mean, RMSE per frame (plotted by `--plot`).

use anyhow::{bail, Result};
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, Cssm2Filter, JitterReading, MethodOptions, XiMode};
use crate::plot::{Axis, Chart, Series, Style, PALETTE};
use crate::receivers::shading_points::{self, BufferPipelines, Population, ShadingPoints};
use crate::reference::Reference;
use crate::scene::Scene;
use crate::studies::accuracy;

/// One row of `measure jitter` and `measure variants`.
#[derive(Debug, serde::Serialize)]
pub struct VariantRow {
    pub scene: String,
    /// The view (`jitter`: magnified or minified; `variants`: the scene's).
    pub view: String,
    pub variant: String,
    pub rmse: f64,
    pub bias: f64,
    pub noise: f64,
    pub chroma_rmse: f64,
    /// `jitter` only: fraction of partial-visibility horizontal neighbours with equal values.
    pub blockiness: f64,
    /// Median GPU ms of the shadow passes and the lookup, per frame (times frames averaged).
    pub ms: f64,
}

/// A scene's shading points and the exact visibility there.
struct Setup {
    gpu_scene: GpuScene,
    points: ShadingPoints,
    measured: Vec<usize>,
    exact: Vec<Vec3>,
}

fn setup(ctx: &GpuContext, scene: &Scene, reference: &Reference) -> Result<Setup> {
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let points = ShadingPoints::find(ctx, scene, &gpu_scene)?;
    let measured = points.measured();
    if measured.is_empty() {
        bail!(
            "{}: no pixel of the camera view shows a lit opaque surface",
            scene.source.display()
        );
    }
    let exact = shading_points::reference_visibility(reference, &points);
    Ok(Setup {
        gpu_scene,
        points,
        measured,
        exact,
    })
}

fn options(scene: &Scene) -> MethodOptions {
    MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    }
}

/// `samples` estimates, each the mean of `frames` consecutive seeds: their accumulated error,
/// the median ms of one frame, and the first estimate (all pixels).
fn estimate(
    ctx: &GpuContext,
    scene: &Scene,
    setup: &Setup,
    options: &MethodOptions,
    samples: u32,
    frames: u32,
) -> Result<accuracy::Accumulated> {
    let method = methods::create("cssm2", ctx, &setup.gpu_scene, options)?;
    let pipelines = BufferPipelines::new(ctx, &setup.gpu_scene, method.as_ref())?;
    // One untimed frame first: lavapipe compiles pipelines on first use.
    shading_points::method_visibility(
        ctx,
        scene,
        &setup.gpu_scene,
        method.as_ref(),
        &pipelines,
        Population::Opaque,
    )?;
    accuracy::accumulate_frames(
        ctx,
        scene,
        &setup.gpu_scene,
        method.as_ref(),
        &pipelines,
        &setup.points,
        &setup.exact,
        samples,
        frames,
    )
}

/// Fraction of horizontal neighbour pairs of measured pixels, the left one with a partial value
/// in some channel, whose values are identical.
fn blockiness(points: &ShadingPoints, v: &[Vec3]) -> f64 {
    let (w, h) = (points.width as usize, points.height as usize);
    let (mut pairs, mut equal) = (0usize, 0usize);
    for y in 0..h {
        for x in 0..w - 1 {
            let (a, b) = (y * w + x, y * w + x + 1);
            if points.positions[a].is_none() || points.positions[b].is_none() {
                continue;
            }
            let partial = (0..3).any(|c| v[a][c] > 0.0 && v[a][c] < 1.0);
            if partial {
                pairs += 1;
                equal += (v[a] == v[b]) as usize;
            }
        }
    }
    equal as f64 / pairs.max(1) as f64
}

#[allow(clippy::too_many_arguments)]
fn row(
    ctx: &GpuContext,
    scene: &Scene,
    setup: &Setup,
    view: &str,
    variant: &str,
    options: &MethodOptions,
    samples: u32,
    frames: u32,
) -> Result<VariantRow> {
    eprintln!("cssm: measuring {view}: {variant}");
    let run = estimate(ctx, scene, setup, options, samples, frames)?;
    let acc = &run.accumulator;
    Ok(VariantRow {
        scene: scene.source.display().to_string(),
        view: view.into(),
        variant: variant.into(),
        rmse: acc.rmse(),
        bias: acc.bias(&run.reference),
        noise: acc.noise(),
        chroma_rmse: run.chroma_rmse,
        blockiness: blockiness(&setup.points, &run.first),
        ms: run.ms * frames as f64,
    })
}

/// The jitter study.
pub fn jitter(ctx: &GpuContext, scene: &Scene, seeds: u32) -> Result<Vec<VariantRow>> {
    let reference = Reference::new(scene);
    let mut rows = Vec::new();
    let (w, h) = scene.image_size;
    for (view, map, image) in [
        ("magnified (256^2 map)", 256, (w, h)),
        (
            "minified (2048^2 map, quarter image)",
            2048,
            ((w / 4).max(8), (h / 4).max(8)),
        ),
    ] {
        let mut s = scene.clone();
        s.shadow_map_size = map;
        s.image_size = image;
        let setup = setup(ctx, &s, &reference)?;
        for (name, reading) in [
            ("texels (the kit)", JitterReading::Texels),
            ("texture coordinates", JitterReading::TextureCoordinates),
            ("no jitter", JitterReading::Off),
        ] {
            let options = MethodOptions {
                jitter: reading,
                ..options(&s)
            };
            rows.push(row(ctx, &s, &setup, view, name, &options, seeds, 1)?);
        }
    }
    Ok(rows)
}

/// The variants study.
pub fn variants(ctx: &GpuContext, scene: &Scene, seeds: u32) -> Result<Vec<VariantRow>> {
    let reference = Reference::new(scene);
    let setup = setup(ctx, scene, &reference)?;
    // The paper's CSSM2: an independent xi per channel.
    let base = MethodOptions {
        xi: XiMode::Independent,
        ..options(scene)
    };
    let run = |name: &str, options: &MethodOptions, frames: u32| {
        row(
            ctx,
            scene,
            &setup,
            "scene camera",
            name,
            options,
            seeds,
            frames,
        )
    };
    let paper = run("paper: 13 single taps, xi per channel", &base, 1)?;
    let bilinear_options = MethodOptions {
        filter: Cssm2Filter::Bilinear,
        ..base.clone()
    };
    let bilinear = run("13 bilinear taps", &bilinear_options, 1)?;
    // Equal run time: the paper's filter, averaged over the frames the bilinear time buys.
    let frames = (bilinear.ms / paper.ms).round().max(1.0) as u32;
    let equal_time = run(
        &format!("paper, mean of {frames} frame(s): the bilinear filter's time"),
        &base,
        frames,
    )?;
    let shared = MethodOptions {
        xi: XiMode::Shared,
        ..base.clone()
    };
    let shared_row = run(
        "one xi shared by the channels (the kit's default)",
        &shared,
        1,
    )?;
    let both = MethodOptions {
        filter: Cssm2Filter::Bilinear,
        xi: XiMode::Shared,
        ..base.clone()
    };
    let both_row = run("bilinear taps and a shared xi", &both, 1)?;
    let stratified = MethodOptions {
        xi: XiMode::Stratified,
        ..base
    };
    let stratified_row = run(
        "a shared xi stratified over texels per surface (R2, --xi stratified)",
        &stratified,
        1,
    )?;
    Ok(vec![
        paper,
        bilinear,
        equal_time,
        shared_row,
        both_row,
        stratified_row,
    ])
}

/// RMSE per frame of the running mean and of exponential averages, for one xi mode.
#[derive(Debug, serde::Serialize)]
pub struct TemporalRow {
    pub scene: String,
    pub xi: String,
    pub frame: u32,
    pub rmse_single: f64,
    pub rmse_mean: f64,
    pub rmse_ema_0_25: f64,
    pub rmse_ema_0_1: f64,
}

/// The temporal study: `frames` frames, a new seed each.
pub fn temporal(ctx: &GpuContext, scene: &Scene, frames: u32) -> Result<Vec<TemporalRow>> {
    let reference = Reference::new(scene);
    let setup = setup(ctx, scene, &reference)?;
    let exact: Vec<Vec3> = setup.measured.iter().map(|&i| setup.exact[i]).collect();
    let rmse = |v: &[Vec3]| -> f64 {
        let sq: f64 = v
            .iter()
            .zip(&exact)
            .map(|(a, b)| (*a - *b).length_squared() as f64)
            .sum();
        (sq / (3.0 * v.len() as f64)).sqrt()
    };
    let mut rows = Vec::new();
    for (name, xi) in [
        ("per channel", XiMode::Independent),
        ("shared", XiMode::Shared),
        ("golden", XiMode::Golden),
    ] {
        let options = MethodOptions {
            xi,
            ..options(scene)
        };
        let method = methods::create("cssm2", ctx, &setup.gpu_scene, &options)?;
        let pipelines = BufferPipelines::new(ctx, &setup.gpu_scene, method.as_ref())?;
        let n = exact.len();
        let (mut mean, mut ema25, mut ema10) = (
            vec![Vec3::ZERO; n],
            vec![Vec3::ZERO; n],
            vec![Vec3::ZERO; n],
        );
        let mut s = scene.clone();
        for k in 0..frames {
            s.seed = scene.seed.wrapping_add(k);
            let (v, _) = shading_points::method_visibility(
                ctx,
                &s,
                &setup.gpu_scene,
                method.as_ref(),
                &pipelines,
                Population::Opaque,
            )?;
            let v: Vec<Vec3> = setup.measured.iter().map(|&i| v[i]).collect();
            for i in 0..n {
                let d = v[i] - mean[i];
                mean[i] += d / (k + 1) as f32;
                // The first frame seeds the averages, as an engine's history buffer would.
                let (a25, a10) = if k == 0 { (1.0, 1.0) } else { (0.25, 0.1) };
                ema25[i] = ema25[i].lerp(v[i], a25);
                ema10[i] = ema10[i].lerp(v[i], a10);
            }
            rows.push(TemporalRow {
                scene: scene.source.display().to_string(),
                xi: name.into(),
                frame: k + 1,
                rmse_single: rmse(&v),
                rmse_mean: rmse(&mean),
                rmse_ema_0_25: rmse(&ema25),
                rmse_ema_0_1: rmse(&ema10),
            });
        }
    }
    Ok(rows)
}

/// The convergence chart of `temporal`'s rows.
pub fn temporal_chart(rows: &[TemporalRow], note: &str) -> Chart {
    let mut series = Vec::new();
    for (k, xi) in ["per channel", "shared"].into_iter().enumerate() {
        let pick = |f: fn(&TemporalRow) -> f64| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.xi == xi)
                .map(|r| (r.frame as f64, f(r)))
                .collect()
        };
        let style = if k == 0 { Style::Line } else { Style::Dashed };
        series.push(Series::new(
            &format!("running mean, xi {xi}"),
            PALETTE[0],
            style,
            pick(|r| r.rmse_mean),
        ));
        series.push(Series::new(
            &format!("exponential, alpha 0.25, xi {xi}"),
            PALETTE[1],
            style,
            pick(|r| r.rmse_ema_0_25),
        ));
        series.push(Series::new(
            &format!("exponential, alpha 0.1, xi {xi}"),
            PALETTE[2],
            style,
            pick(|r| r.rmse_ema_0_1),
        ));
    }
    Chart {
        title: "Temporal accumulation: a new seed per frame".into(),
        note: note.into(),
        x: Axis::log("frames"),
        y: Axis::log("RMSE against the reference"),
        series,
    }
}
