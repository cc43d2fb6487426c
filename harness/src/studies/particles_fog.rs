//! `cssm measure`: the studies behind the particle and fog design choices (docs/particles_fog.md).
//!
//! - `particles`: per-fragment against per-vertex shadow lookup (apply time, and the noise of the
//!   lit image over seeds where particles cover it), and the planar billboards of the paper
//!   against the depth spread over each particle's sphere (banding: the high-frequency part of
//!   the mean visibility along a vertical line through the smoke, which seeds cannot average out).
//! - `fog`: Mitchell's planes against the ray march at several counts (apply time; error of the
//!   fog's light against a converged ray march, split into the seed-mean's error, which is the
//!   banding, and the per-pixel noise), and clipping the planes to the light's volume.

use anyhow::{bail, Result};
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::receivers::camera::{self, LitPipelines, RenderOutput};
use crate::receivers::probe::{self, ProbeOptions, ProbePoint};
use crate::scene::{FogMethod, ParticleLighting, Scene};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `reps` frames with different seeds: their images and the median apply (camera) time.
fn frames(
    ctx: &GpuContext,
    scene: &Scene,
    algo: &str,
    reps: u32,
) -> Result<(Vec<RenderOutput>, f64)> {
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let method = methods::create(algo, ctx, &gpu_scene, &options)?;
    let pipelines = LitPipelines::new(ctx, scene, &gpu_scene, method.as_ref())?;
    // One untimed frame first (pipeline warm-up).
    camera::render_with(ctx, scene, &gpu_scene, method.as_ref(), &pipelines)?;
    let mut out = Vec::new();
    let mut apply = Vec::new();
    let mut s = scene.clone();
    for k in 0..reps {
        s.seed = scene.seed.wrapping_add(k);
        let frame = camera::render_with(ctx, &s, &gpu_scene, method.as_ref(), &pipelines)?;
        apply.push(
            frame
                .timings
                .iter()
                .filter(|(n, _)| n.starts_with("camera"))
                .map(|(_, ms)| ms)
                .sum::<f64>(),
        );
        out.push(frame);
    }
    Ok((out, median(apply)))
}

/// Mean over `pixels` of the per-pixel standard deviation of the radiance over the frames.
fn image_noise(frames: &[RenderOutput], pixels: &[usize]) -> f64 {
    let n = frames.len() as f64;
    let mut total = 0.0;
    for &i in pixels {
        for c in 0..3 {
            let mean = frames.iter().map(|f| f.radiance[i][c] as f64).sum::<f64>() / n;
            let var = frames
                .iter()
                .map(|f| (f.radiance[i][c] as f64 - mean).powi(2))
                .sum::<f64>()
                / (n - 1.0).max(1.0);
            total += var.sqrt();
        }
    }
    total / (3.0 * pixels.len().max(1) as f64)
}

/// One row of `cssm measure particles`.
#[derive(Debug, serde::Serialize)]
pub struct ParticleRow {
    pub lighting: String,
    pub depth_spread: f32,
    pub apply_ms: f64,
    pub particle_noise: f64,
    pub banding: f64,
}

/// The particle study on `scene` (which must have particles) with CSSM2.
pub fn particles(ctx: &GpuContext, scene: &Scene, reps: u32) -> Result<Vec<ParticleRow>> {
    if scene.particles.is_empty() {
        bail!(
            "{}: `measure particles` needs a scene with `[[particles]]`",
            scene.source.display()
        );
    }
    // Pixels the particles cover: where the image changes when they are removed.
    let mut bare = scene.clone();
    bare.particles.clear();
    let (without, _) = frames(ctx, &bare, "cssm2", 1)?;
    // A vertical line through the middle of the smoke, for the banding profile.
    let (lo, hi) = particle_bounds(scene);
    let line: Vec<ProbePoint> = (0..96)
        .map(|k| {
            let y = lo.y + (hi.y - lo.y) * (k as f32 + 0.5) / 96.0;
            Vec3::new(0.5 * (lo.x + hi.x) + 0.13, y, 0.5 * (lo.z + hi.z) + 0.07).into()
        })
        .collect();
    let mut rows = Vec::new();
    for (lighting, spread) in [
        (ParticleLighting::Fragment, 0.0),
        (ParticleLighting::Vertex, 0.0),
        (ParticleLighting::Fragment, 1.0),
    ] {
        let mut s = scene.clone();
        s.particle_lighting = lighting;
        for system in &mut s.particles {
            system.depth_spread = spread;
        }
        let (images, apply_ms) = frames(ctx, &s, "cssm2", reps)?;
        let covered: Vec<usize> = (0..without[0].radiance.len())
            .filter(|&i| {
                let (a, b) = (images[0].radiance[i], without[0].radiance[i]);
                (0..3).any(|c| (a[c] - b[c]).abs() > 1e-3)
            })
            .collect();
        let particle_noise = image_noise(&images, &covered);
        // Banding: the mean profile over 256 seeds (its noise about 0.008), minus its 9-point
        // moving average.
        let gpu_scene = GpuScene::upload(ctx, &s)?;
        let options = MethodOptions {
            shadow_map_size: s.shadow_map_size,
            ..Default::default()
        };
        let method = methods::create("cssm2", ctx, &gpu_scene, &options)?;
        let profile = probe::probe(
            ctx,
            &s,
            &gpu_scene,
            method.as_ref(),
            &line,
            &ProbeOptions {
                seeds: 256,
                ..Default::default()
            },
        )?;
        let v: Vec<f64> = profile.mean.iter().map(|m| m.x as f64).collect();
        let mut sq = 0.0;
        for k in 4..v.len() - 4 {
            let smooth = v[k - 4..=k + 4].iter().sum::<f64>() / 9.0;
            sq += (v[k] - smooth).powi(2);
        }
        rows.push(ParticleRow {
            lighting: format!("{lighting:?}").to_lowercase(),
            depth_spread: spread,
            apply_ms,
            particle_noise,
            banding: (sq / (v.len() - 8) as f64).sqrt(),
        });
    }
    Ok(rows)
}

fn particle_bounds(scene: &Scene) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in scene.particles.iter().flat_map(|s| &s.particles) {
        lo = lo.min(p.center);
        hi = hi.max(p.center);
    }
    (lo, hi)
}

/// One row of `cssm measure fog`.
#[derive(Debug, serde::Serialize)]
pub struct FogRow {
    pub method: String,
    pub count: u32,
    pub clip_to_light: bool,
    pub apply_ms: f64,
    /// RMS error of the fog's light (image minus the fog-free image) against the converged one,
    /// per frame.
    pub rmse: f64,
    /// RMS error of the mean over the frames: the structured part (banding) that seeds keep.
    pub mean_error: f64,
    /// Mean per-pixel standard deviation over the frames.
    pub noise: f64,
}

/// The fog study on `scene` (which must have `[fog]`) with CSSM2.
pub fn fog(ctx: &GpuContext, scene: &Scene, reps: u32) -> Result<Vec<FogRow>> {
    let Some(base) = scene.fog.clone() else {
        bail!(
            "{}: `measure fog` needs a scene with `[fog]`",
            scene.source.display()
        );
    };
    let mut bare = scene.clone();
    bare.fog = None;
    let (without, _) = frames(ctx, &bare, "cssm2", 1)?;
    let fog_light = |f: &RenderOutput| -> Vec<[f64; 3]> {
        f.radiance
            .iter()
            .zip(&without[0].radiance)
            .map(|(a, b)| [0, 1, 2].map(|c| (a[c] - b[c]) as f64))
            .collect()
    };
    // Converged: a ray march of 512 steps averaged over 8 seeds.
    let mut converged_scene = scene.clone();
    let fog = converged_scene.fog.as_mut().unwrap();
    fog.method = FogMethod::Raymarch;
    fog.planes = 512;
    let (converged_frames, _) = frames(ctx, &converged_scene, "cssm2", 8)?;
    let n = without[0].radiance.len();
    let mut converged = vec![[0.0f64; 3]; n];
    for f in &converged_frames {
        for (acc, v) in converged.iter_mut().zip(fog_light(f)) {
            for c in 0..3 {
                acc[c] += v[c] / converged_frames.len() as f64;
            }
        }
    }
    let mut rows = Vec::new();
    let mut cases = vec![];
    for count in [32, 64, 128, 256] {
        cases.push((FogMethod::Planes, count, true));
    }
    cases.push((FogMethod::Planes, base.planes, false));
    for count in [8, 16, 32, 64] {
        cases.push((FogMethod::Raymarch, count, true));
    }
    for (method, count, clip) in cases {
        let mut s = scene.clone();
        let f = s.fog.as_mut().unwrap();
        f.method = method;
        f.planes = count;
        f.clip_to_light = clip;
        let (images, apply_ms) = frames(ctx, &s, "cssm2", reps)?;
        let lights: Vec<Vec<[f64; 3]>> = images.iter().map(fog_light).collect();
        let k = lights.len() as f64;
        let (mut sq, mut mean_sq, mut noise) = (0.0, 0.0, 0.0);
        for i in 0..n {
            for c in 0..3 {
                let mean = lights.iter().map(|l| l[i][c]).sum::<f64>() / k;
                mean_sq += (mean - converged[i][c]).powi(2);
                for l in &lights {
                    sq += (l[i][c] - converged[i][c]).powi(2);
                }
                let var = lights.iter().map(|l| (l[i][c] - mean).powi(2)).sum::<f64>()
                    / (k - 1.0).max(1.0);
                noise += var.sqrt();
            }
        }
        rows.push(FogRow {
            method: format!("{method:?}").to_lowercase(),
            count,
            clip_to_light: clip,
            apply_ms,
            rmse: (sq / (3.0 * n as f64 * k)).sqrt(),
            mean_error: (mean_sq / (3.0 * n as f64)).sqrt(),
            noise: noise / (3.0 * n as f64),
        });
    }
    Ok(rows)
}
