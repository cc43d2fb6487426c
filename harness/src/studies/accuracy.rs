//! `cssm accuracy`: each method's error against the exact reference at the camera's shading
//! points that face the light, of both populations (the nearest opaque surface of each pixel,
//! and the nearest translucent surface in front of it: lit transmitter faces and translucent
//! receivers, where colour-only maps are wrong). RMSE over both, and per population; mean bias
//! of the visibility per channel, noise (per-pixel standard deviation over seeds), the error's
//! chroma part (the paper's main artifact is hue variation), FLIP between the lit images, and
//! the method's GPU time. The lit image here is ambient + direct x visibility per pixel
//! (harness/wgsl/surface_buffers.wgsl), for every method and for the reference alike.

use anyhow::Result;
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::ShadowMethod;
use crate::receivers::shading_points::{
    method_visibility, reference_visibility, BufferPipelines, Population, ShadingPoints,
};
use crate::reference::Reference;
use crate::scene::Scene;

/// One row of `cssm accuracy` (and its `--json` record).
#[derive(Clone, Debug, serde::Serialize)]
pub struct AccuracyRecord {
    pub scene: String,
    pub algo: String,
    /// Root mean square error of the visibility over the measured points of both populations,
    /// channels and seeds.
    pub rmse: f64,
    /// The same over the opaque population alone (every other statistic below is of it).
    pub rmse_opaque: f64,
    /// The same over the translucent population alone; None where the view has none.
    pub rmse_translucent: Option<f64>,
    /// Measured points of each population.
    pub opaque_points: usize,
    pub translucent_points: usize,
    pub rmse_r: f64,
    pub rmse_g: f64,
    pub rmse_b: f64,
    /// Mean of (mean over seeds - reference) over pixels and channels.
    pub bias: f64,
    /// Mean over pixels and channels of the standard deviation over seeds (0 for one seed).
    pub noise: f64,
    /// RMSE of the error once each pixel's luminance is removed: hue and saturation errors.
    pub chroma_rmse: f64,
    /// Mean FLIP error of the first seed's lit image against the reference's.
    pub flip: f64,
    /// Median GPU milliseconds of the shadow passes plus the lookup pass.
    pub ms: f64,
    /// `--algo auto`: the method it chose, and why (None for the other methods).
    pub chosen: Option<String>,
    pub reason: Option<String>,
}

fn luminance(v: Vec3) -> f32 {
    0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z
}

/// Per-pixel running mean and squared deviation (Welford) over seeds, in f64.
pub struct Accumulator {
    pub n: u32,
    pub mean: Vec<[f64; 3]>,
    m2: Vec<[f64; 3]>,
    /// Sum over seeds of the squared error, per pixel and channel.
    sq_err: Vec<[f64; 3]>,
}

impl Accumulator {
    pub fn new(len: usize) -> Self {
        Self {
            n: 0,
            mean: vec![[0.0; 3]; len],
            m2: vec![[0.0; 3]; len],
            sq_err: vec![[0.0; 3]; len],
        }
    }

    pub fn add(&mut self, v: &[Vec3], reference: &[Vec3], chroma_sq: &mut f64) {
        self.n += 1;
        let n = self.n as f64;
        for i in 0..v.len() {
            let e = v[i] - reference[i];
            let chroma = (v[i] - Vec3::splat(luminance(v[i])))
                - (reference[i] - Vec3::splat(luminance(reference[i])));
            *chroma_sq += chroma.length_squared() as f64 / 3.0;
            for c in 0..3 {
                let x = v[i][c] as f64;
                let d = x - self.mean[i][c];
                self.mean[i][c] += d / n;
                self.m2[i][c] += d * (x - self.mean[i][c]);
                self.sq_err[i][c] += (e[c] as f64).powi(2);
            }
        }
    }

    /// Root mean square error of channel c over pixels and samples.
    pub fn channel_rmse(&self, c: usize) -> f64 {
        let samples = self.mean.len() as f64 * self.n.max(1) as f64;
        (self.sq_err.iter().map(|e| e[c]).sum::<f64>() / samples).sqrt()
    }

    /// Root mean square error over pixels, channels and samples.
    pub fn rmse(&self) -> f64 {
        ((0..3).map(|c| self.channel_rmse(c).powi(2)).sum::<f64>() / 3.0).sqrt()
    }

    /// Mean over pixels and channels of (mean over samples - reference).
    pub fn bias(&self, reference: &[Vec3]) -> f64 {
        self.mean
            .iter()
            .zip(reference)
            .map(|(m, e)| (0..3).map(|c| m[c] - e[c] as f64).sum::<f64>() / 3.0)
            .sum::<f64>()
            / self.mean.len().max(1) as f64
    }

    /// Mean over pixels and channels of the standard deviation over samples.
    pub fn noise(&self) -> f64 {
        (0..self.mean.len())
            .map(|i| (0..3).map(|c| self.std(i, c)).sum::<f64>() / 3.0)
            .sum::<f64>()
            / self.mean.len().max(1) as f64
    }

    /// Standard deviation over seeds at pixel i, channel c (n - 1 in the denominator).
    pub fn std(&self, i: usize, c: usize) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2[i][c] / (self.n - 1) as f64).sqrt()
        }
    }
}

/// The shading points of both populations, each with the reference's visibility there; the
/// translucent population only where the view has measured points of it.
pub struct Populations {
    pub opaque: (ShadingPoints, Vec<Vec3>),
    pub translucent: Option<(ShadingPoints, Vec<Vec3>)>,
}

impl Populations {
    pub fn find(
        ctx: &GpuContext,
        scene: &Scene,
        gpu_scene: &GpuScene,
        reference: &Reference,
    ) -> Result<Self> {
        let with_reference = |population| -> Result<(ShadingPoints, Vec<Vec3>)> {
            let p = ShadingPoints::find_population(ctx, scene, gpu_scene, population)?;
            let exact = reference_visibility(reference, &p);
            Ok((p, exact))
        };
        let translucent = with_reference(Population::Translucent)?;
        Ok(Self {
            opaque: with_reference(Population::Opaque)?,
            translucent: (!translucent.0.measured().is_empty()).then_some(translucent),
        })
    }

    /// Measured points: (opaque, translucent).
    pub fn counts(&self) -> (usize, usize) {
        let n = |p: &(ShadingPoints, Vec<Vec3>)| p.0.measured().len();
        (n(&self.opaque), self.translucent.as_ref().map_or(0, n))
    }
}

/// The RMSE over both populations: the root of the point-weighted mean of their squared errors.
pub fn combined_rmse(opaque: (usize, f64), translucent: Option<(usize, f64)>) -> f64 {
    let (n, e) = translucent.map_or((0, 0.0), |t| t);
    let total = (opaque.0 + n).max(1) as f64;
    ((opaque.0 as f64 * opaque.1.powi(2) + n as f64 * e.powi(2)) / total).sqrt()
}

/// `accumulate_frames` over both populations: (RMSE over both, opaque run, translucent RMSE).
#[allow(clippy::too_many_arguments)]
pub fn accumulate_populations(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &BufferPipelines,
    points: &Populations,
    samples: u32,
    frames: u32,
) -> Result<(f64, Accumulated, Option<f64>)> {
    let run = |(p, exact): &(ShadingPoints, Vec<Vec3>)| {
        accumulate_frames(
            ctx, scene, gpu_scene, method, pipelines, p, exact, samples, frames,
        )
    };
    let opaque = run(&points.opaque)?;
    let translucent = match &points.translucent {
        Some(t) => Some(run(t)?.accumulator.rmse()),
        None => None,
    };
    let (n_opaque, n_translucent) = points.counts();
    let rmse = combined_rmse(
        (n_opaque, opaque.accumulator.rmse()),
        translucent.map(|e| (n_translucent, e)),
    );
    Ok((rmse, opaque, translucent))
}

/// Measures `method` over `seeds` seeds (scene.seed, +1, ...) at the measured points of both
/// populations.
pub fn evaluate(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    points: &Populations,
    seeds: u32,
) -> Result<AccuracyRecord> {
    let pipelines = BufferPipelines::new(ctx, gpu_scene, method)?;
    let (rmse, run, rmse_translucent) = accumulate_populations(
        ctx,
        scene,
        gpu_scene,
        method,
        &pipelines,
        points,
        seeds.max(1),
        1,
    )?;
    let acc = &run.accumulator;
    let (r, g, b) = (
        acc.channel_rmse(0),
        acc.channel_rmse(1),
        acc.channel_rmse(2),
    );
    let (opaque_points, translucent_points) = points.counts();
    Ok(AccuracyRecord {
        scene: scene.source.display().to_string(),
        algo: method.name().to_string(),
        rmse,
        rmse_opaque: acc.rmse(),
        rmse_translucent,
        opaque_points,
        translucent_points,
        rmse_r: r,
        rmse_g: g,
        rmse_b: b,
        bias: acc.bias(&run.reference),
        noise: acc.noise(),
        chroma_rmse: run.chroma_rmse,
        flip: flip_error(&points.opaque.0, &run.first, &points.opaque.1) as f64,
        ms: run.ms,
        chosen: method.choice().map(|c| c.chosen.to_string()),
        reason: method.choice().map(|c| c.reason.clone()),
    })
}

/// `samples` estimates of a method's visibility, each the mean of `frames` consecutive seeds (a
/// new seed per frame, accumulated as a renderer's history would), against the reference.
pub struct Accumulated {
    /// Over the estimates, at the measured points.
    pub accumulator: Accumulator,
    /// The reference at the measured points.
    pub reference: Vec<Vec3>,
    /// RMSE once each pixel's luminance is removed.
    pub chroma_rmse: f64,
    /// Median GPU milliseconds of one frame (shadow passes and lookup).
    pub ms: f64,
    /// The first estimate, at every pixel.
    pub first: Vec<Vec3>,
}

/// Runs `samples` x `frames` frames of `method` from the scene's seed on and accumulates them.
#[allow(clippy::too_many_arguments)]
pub fn accumulate_frames(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    method: &dyn ShadowMethod,
    pipelines: &BufferPipelines,
    points: &ShadingPoints,
    reference: &[Vec3],
    samples: u32,
    frames: u32,
) -> Result<Accumulated> {
    let measured = points.measured();
    if measured.is_empty() {
        anyhow::bail!(
            "{}: no pixel of the camera view shows a lit {:?} surface",
            scene.source.display(),
            points.population
        );
    }
    let reference_m: Vec<Vec3> = measured.iter().map(|&i| reference[i]).collect();
    let mut accumulator = Accumulator::new(measured.len());
    let (mut chroma_sq, mut times, mut first) = (0.0, Vec::new(), Vec::new());
    let mut s = scene.clone();
    for k in 0..samples {
        let mut sum = vec![Vec3::ZERO; reference.len()];
        for f in 0..frames {
            s.seed = scene.seed.wrapping_add(k * frames + f);
            let (v, ms) =
                method_visibility(ctx, &s, gpu_scene, method, pipelines, points.population)?;
            times.push(ms);
            for (a, b) in sum.iter_mut().zip(&v) {
                *a += *b / frames as f32;
            }
        }
        let vm: Vec<Vec3> = measured.iter().map(|&i| sum[i]).collect();
        accumulator.add(&vm, &reference_m, &mut chroma_sq);
        if k == 0 {
            first = sum;
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(Accumulated {
        chroma_rmse: (chroma_sq / (measured.len() as f64 * samples as f64)).sqrt(),
        accumulator,
        reference: reference_m,
        ms: times[times.len() / 2],
        first,
    })
}

/// Mean FLIP of the lit composite with `visibility` against the one with the reference.
pub fn flip_error(points: &ShadingPoints, visibility: &[Vec3], reference: &[Vec3]) -> f32 {
    let (w, h) = (points.width, points.height);
    let test = points.composite(visibility);
    let exact = points.composite(reference);
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &exact),
        nv_flip::FlipImageRgb8::with_data(w, h, &test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&error).mean()
}

/// The records as a markdown table.
pub fn table(records: &[AccuracyRecord], seeds: u32) -> String {
    let (n_opaque, n_translucent) = records
        .first()
        .map_or((0, 0), |r| (r.opaque_points, r.translucent_points));
    let mut out = format!(
        "Visibility error against the exact reference at the camera's lit shading points, {seeds} seed(s): \
         {n_opaque} on opaque surfaces, {n_translucent} on translucent ones; the columns after the \
         RMSEs are of the opaque points\n\n\
         | method | RMSE | RMSE opaque | RMSE translucent | RMSE r, g, b | bias | noise | chroma RMSE | FLIP | ms |\n\
         |---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in records {
        out.push_str(&format!(
            "| {} | {:.4} | {:.4} | {} | {:.4}, {:.4}, {:.4} | {:+.4} | {:.4} | {:.4} | {:.4} | {:.1} |\n",
            match &r.chosen {
                Some(c) => format!("auto: {c}"),
                None => r.algo.clone(),
            },
            r.rmse,
            r.rmse_opaque,
            r.rmse_translucent
                .map_or_else(|| "-".to_string(), |e| format!("{e:.4}")),
            r.rmse_r,
            r.rmse_g,
            r.rmse_b,
            r.bias,
            r.noise,
            r.chroma_rmse,
            r.flip,
            r.ms
        ));
    }
    out
}
