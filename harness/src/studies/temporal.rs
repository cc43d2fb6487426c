//! `cssm temporal`: what still frames cannot show. The light turns (`orbit_axis`) by
//! `orbit_deg` over `frames` frames, a new seed each frame, and each method's visibility at the
//! camera's shading points is compared with the exact reference of each frame:
//! - `flicker`: the mean over points, channels and consecutive frames of |v(f) - v(f-1)|, minus
//!   the reference's own mean change: the temporal noise a viewer sees as crawling;
//! - `rmse`: the mean over frames of each frame's RMSE;
//! - `lag`: the RMSE over the points and frames where the reference changed by more than
//!   `LAG_CHANGE` (a history would show ghosting there);
//! - `ms`: the median frame time (shadow passes and the lookup).
//!
//! The points are those lit in every frame (the camera does not move). Histories: `none` (each
//! frame on its own) and `reproject`, the kit's temporal accumulation
//! (wgsl/temporal_visibility.wgsl: reprojection by world position, depth rejection, 3x3
//! neighbourhood and noise clamps, exponential blend of weight `blend`, shortened under a
//! turning light so that it lags each shadow by at most `max_lag` filter radii, the slide
//! measured by wgsl/shadow_motion.wgsl in receivers/shadow_motion.rs), both over the same
//! frames.

use anyhow::{bail, Result};
use glam::{Quat, Vec3};

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods;
use crate::methods::options::XiMode;
use crate::receivers::shading_points::{self, BufferPipelines, Population, ShadingPoints};
use crate::receivers::shadow_motion::ShadowMotion;
use crate::receivers::temporal_history::TemporalHistory;
use crate::reference::Reference;
use crate::scene::{LightKind, Scene};

/// How a frame's visibility is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    /// Each frame on its own.
    None,
    /// Accumulated by wgsl/temporal_visibility.wgsl.
    Reproject,
}

/// A reference change above this (per channel) marks a point and frame for `lag`.
pub const LAG_CHANGE: f32 = 0.05;

/// One row of `cssm temporal` (and its `--json` record).
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalRecord {
    pub scene: String,
    pub algo: String,
    pub history: History,
    /// CSSM2's xi sequence (`--xi`; the other methods ignore it).
    pub xi: XiMode,
    pub frames: u32,
    pub orbit_deg: f32,
    /// Degrees the camera turns over the frames (about the vertical through its target).
    pub camera_orbit_deg: f32,
    /// Points lit in every frame.
    pub points: usize,
    pub flicker: f64,
    /// The reference's own mean change between frames (what `flicker` is net of).
    pub reference_change: f64,
    pub rmse: f64,
    /// Each frame's RMSE, first to last (what `rmse` is the mean of).
    pub frame_rmse: Vec<f64>,
    /// None where the reference changed nowhere by more than `LAG_CHANGE`.
    pub lag: Option<f64>,
    pub ms: f64,
}

/// The axis a light orbits about: the world's up axis, or, for a light within 10 degrees of
/// straight up or down (which turning about up would not move), the x axis.
pub fn orbit_axis(scene: &Scene) -> Vec3 {
    let direction = match scene.light.kind {
        LightKind::Directional { direction } | LightKind::Spot { direction, .. } => direction,
    };
    if direction.normalize_or_zero().y.abs() > 10f32.to_radians().cos() {
        Vec3::X
    } else {
        Vec3::Y
    }
}

/// `scene` with its light turned by `deg` about `orbit_axis` (a spot light about that axis
/// through the scene's centre).
pub fn orbited(scene: &Scene, deg: f32) -> Scene {
    let mut s = scene.clone();
    let q = Quat::from_axis_angle(orbit_axis(scene), deg.to_radians());
    s.light.kind = match scene.light.kind {
        LightKind::Directional { direction } => LightKind::Directional {
            direction: q * direction,
        },
        LightKind::Spot {
            position,
            direction,
            cone_angle_deg,
        } => {
            let (lo, hi) = scene.bounds();
            let centre = (lo + hi) * 0.5;
            LightKind::Spot {
                position: centre + q * (position - centre),
                direction: q * direction,
                cone_angle_deg,
            }
        }
    };
    s
}

/// What `measure` runs.
pub struct Motion<'a> {
    pub frames: u32,
    /// Degrees the light turns over the frames.
    pub orbit_deg: f32,
    /// Degrees the camera turns over the frames, about the vertical through its target.
    pub camera_orbit_deg: f32,
    pub histories: &'a [History],
    /// `reproject`: the current frame's weight.
    pub blend: f32,
    /// `reproject`: the noise clamp in standard deviations (`TEMPORAL_NOISE_SIGMAS`; 0: off).
    pub noise_clamp: f32,
    /// `reproject`: the most a history may lag its moving shadow, in filter radii
    /// (`TEMPORAL_MAX_LAG`, fed by wgsl/shadow_motion.wgsl; 0: off).
    pub max_lag: f32,
}

/// Measures every method of `algos` over the frames of `motion`.
pub fn measure(
    ctx: &GpuContext,
    scene: &Scene,
    algos: &[String],
    options: &methods::MethodOptions,
    motion: &Motion<'_>,
    progress: &dyn Fn(&str),
) -> Result<Vec<TemporalRecord>> {
    let Motion {
        frames,
        orbit_deg,
        camera_orbit_deg,
        histories,
        blend,
        noise_clamp,
        max_lag,
    } = *motion;
    if !(blend > 0.0 && blend <= 1.0) {
        bail!("--blend {blend}: the current frame's weight must be in (0, 1]");
    }
    if frames < 2 {
        bail!("--frames {frames}: flicker needs at least 2 frames");
    }
    if !orbit_deg.is_finite() {
        bail!("--orbit-deg {orbit_deg}: not a finite angle");
    }
    if !camera_orbit_deg.is_finite() {
        bail!("--camera-orbit-deg {camera_orbit_deg}: not a finite angle");
    }
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let frame_scene = |f: u32| {
        let t = f as f32 / (frames - 1) as f32;
        let mut s = orbited(scene, orbit_deg * t);
        let turn = Quat::from_rotation_y((camera_orbit_deg * t).to_radians());
        s.camera.position = s.camera.target + turn * (s.camera.position - s.camera.target);
        s.seed = scene.seed.wrapping_add(f);
        s
    };
    // The pixels lit in every frame (each frame's surface there), and the reference at them.
    let mut lit: Option<Vec<bool>> = None;
    let mut positions: Vec<Vec<Option<Vec3>>> = Vec::new();
    let mut normals: Vec<Vec<Vec3>> = Vec::new();
    for f in 0..frames {
        let s = frame_scene(f);
        let p = ShadingPoints::find_population(ctx, &s, &gpu_scene, Population::Opaque)?;
        let measured: std::collections::HashSet<usize> = p.measured().into_iter().collect();
        let now: Vec<bool> = (0..p.positions.len())
            .map(|i| measured.contains(&i))
            .collect();
        lit = Some(match lit {
            None => now,
            Some(before) => before.iter().zip(&now).map(|(a, b)| *a && *b).collect(),
        });
        positions.push(p.positions.clone());
        normals.push(p.normals.clone());
    }
    let keep: Vec<usize> = lit
        .unwrap_or_default()
        .iter()
        .enumerate()
        .filter_map(|(i, &l)| l.then_some(i))
        .collect();
    if keep.is_empty() {
        bail!(
            "{}: no shading point is lit in every frame of the orbit",
            scene.source.display()
        );
    }
    let mut reference = Vec::new();
    for f in 0..frames {
        progress(&format!("reference, frame {}/{frames}", f + 1));
        let at: Vec<Vec3> = keep
            .iter()
            .map(|&i| positions[f as usize][i].unwrap())
            .collect();
        reference.push(Reference::new(&frame_scene(f)).visibility_many(&at));
    }
    let (width, height) = scene.image_size;
    // The shadows' motion, where a history is kept, the light turns and the bound is on: one
    // depth map and pass for every method (each divides by its own filter radius).
    let shadow_motion =
        (histories.contains(&History::Reproject) && max_lag > 0.0 && orbit_deg != 0.0)
            .then(|| ShadowMotion::new(ctx, &gpu_scene, options, positions[0].len()))
            .transpose()?;
    let mut out = Vec::new();
    for algo in algos {
        let method = methods::create_for(algo, ctx, scene, &gpu_scene, options)?;
        let pipelines = BufferPipelines::new(ctx, &gpu_scene, method.as_ref())?;
        let history =
            TemporalHistory::new(ctx, width, height, &positions[0], noise_clamp, max_lag)?;
        let radius = methods::filter_radius_texels(method.as_ref(), options)?;
        let mut previous_clip = frame_scene(0).clip_from_world();
        let mut previous_light = frame_scene(0).shadow_light().light_from_world;
        let mut runs: Vec<Run> = histories.iter().map(|&h| Run::new(h)).collect();
        let mut times = Vec::new();
        for f in 0..frames {
            progress(&format!("{algo}, frame {}/{frames}", f + 1));
            let s = frame_scene(f);
            let (v, ms) = shading_points::method_visibility(
                ctx,
                &s,
                &gpu_scene,
                method.as_ref(),
                &pipelines,
                Population::Opaque,
            )?;
            times.push(ms);
            let clip = s.clip_from_world();
            let filtered = if histories.contains(&History::Reproject) {
                // A still camera keeps the first frame's positions, uploaded at creation.
                if camera_orbit_deg != 0.0 && f > 0 {
                    history.set_positions(ctx, &positions[f as usize]);
                }
                let radii = match &shadow_motion {
                    Some(m) if f > 0 => {
                        let at = (&positions[f as usize][..], &normals[f as usize][..]);
                        Some(m.radii(ctx, &s, &gpu_scene, at, previous_light, radius)?)
                    }
                    _ => None,
                };
                Some(history.accumulate(ctx, &v, radii.as_deref(), clip, previous_clip, blend)?)
            } else {
                None
            };
            previous_clip = clip;
            previous_light = s.shadow_light().light_from_world;
            for run in &mut runs {
                let frame = match run.history {
                    History::None => &v,
                    History::Reproject => filtered.as_ref().unwrap(),
                };
                let at: Vec<Vec3> = keep.iter().map(|&i| frame[i]).collect();
                run.add(&at, &reference, f as usize);
            }
        }
        times.sort_by(f64::total_cmp);
        for run in runs {
            out.push(run.record(
                scene,
                method.name(),
                options.xi,
                motion,
                keep.len(),
                times[times.len() / 2],
            ));
        }
    }
    Ok(out)
}

/// The markdown table of `records`.
pub fn table(records: &[TemporalRecord]) -> String {
    let mut out = String::from(
        "| method | history | xi | frames | light orbit (deg) | camera orbit (deg) | points | flicker | reference change | RMSE | lag | ms |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in records {
        out.push_str(&format!(
            "| {} | {:?} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {} | {:.1} |\n",
            r.algo,
            r.history,
            xi_label(r),
            r.frames,
            r.orbit_deg,
            r.camera_orbit_deg,
            r.points,
            r.flicker,
            r.reference_change,
            r.rmse,
            r.lag.map_or_else(|| "-".into(), |e| format!("{e:.4}")),
            r.ms
        ));
    }
    out
}

/// The xi sequence of a CSSM2 row (`-` for methods without one).
pub fn xi_label(r: &TemporalRecord) -> String {
    if r.algo.starts_with("cssm2") {
        format!("{:?}", r.xi).to_lowercase()
    } else {
        "-".into()
    }
}

/// One history's sums over the frames of one method.
struct Run {
    history: History,
    previous: Option<Vec<Vec3>>,
    change: f64,
    reference_change: f64,
    changes: usize,
    rmse_sum: f64,
    frame_rmse: Vec<f64>,
    frames: usize,
    lag_sq: f64,
    lag_n: usize,
}

impl Run {
    fn new(history: History) -> Self {
        Self {
            history,
            previous: None,
            change: 0.0,
            reference_change: 0.0,
            changes: 0,
            rmse_sum: 0.0,
            frame_rmse: Vec::new(),
            frames: 0,
            lag_sq: 0.0,
            lag_n: 0,
        }
    }

    /// Frame `f`'s visibility `v` at the kept points, against `reference[f]`.
    fn add(&mut self, v: &[Vec3], reference: &[Vec<Vec3>], f: usize) {
        let r = &reference[f];
        let sq: f64 = v
            .iter()
            .zip(r)
            .map(|(a, b)| (*a - *b).length_squared() as f64 / 3.0)
            .sum();
        let rmse = (sq / v.len() as f64).sqrt();
        self.rmse_sum += rmse;
        self.frame_rmse.push(rmse);
        self.frames += 1;
        if let Some(prev) = &self.previous {
            let r_prev = &reference[f - 1];
            for k in 0..v.len() {
                let dv = (v[k] - prev[k]).abs();
                let dr = (r[k] - r_prev[k]).abs();
                self.change += (dv.x + dv.y + dv.z) as f64 / 3.0;
                self.reference_change += (dr.x + dr.y + dr.z) as f64 / 3.0;
                self.changes += 1;
                if dr.max_element() > LAG_CHANGE {
                    self.lag_sq += (v[k] - r[k]).length_squared() as f64 / 3.0;
                    self.lag_n += 1;
                }
            }
        }
        self.previous = Some(v.to_vec());
    }

    fn record(
        self,
        scene: &Scene,
        algo: &str,
        xi: XiMode,
        motion: &Motion<'_>,
        points: usize,
        ms: f64,
    ) -> TemporalRecord {
        let n = self.changes.max(1) as f64;
        TemporalRecord {
            scene: scene.source.display().to_string(),
            algo: algo.to_string(),
            history: self.history,
            xi,
            frames: motion.frames,
            orbit_deg: motion.orbit_deg,
            camera_orbit_deg: motion.camera_orbit_deg,
            points,
            flicker: self.change / n - self.reference_change / n,
            reference_change: self.reference_change / n,
            rmse: self.rmse_sum / self.frames.max(1) as f64,
            frame_rmse: self.frame_rmse,
            lag: (self.lag_n > 0).then(|| (self.lag_sq / self.lag_n as f64).sqrt()),
            ms,
        }
    }
}
