//! `cssm measure incidence`: where on curved glass the error is. Each method's visibility at the
//! translucent population's shading points (the camera's nearest glass, accuracy.rs) against the
//! exact reference, split by the light's incidence |N.L| at the point: a receiver at grazing
//! incidence spans many depths within one shadow-map texel, so near the terminator (where a
//! wall turns from facing the light to lying behind itself) no shadow map can tell the wall from
//! itself, and the error collects there.

use anyhow::{bail, Result};
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::receivers::shading_points::{method_visibility, BufferPipelines};
use crate::scene::{LightKind, Scene};
use crate::studies::accuracy::Populations;

/// The |N.L| bins, as lower bounds (the last runs to 1).
pub const BINS: [f32; 5] = [0.0, 0.1, 0.2, 0.4, 0.7];

/// One row: a method in one incidence bin.
#[derive(Clone, Debug, serde::Serialize)]
pub struct IncidenceRow {
    pub algo: String,
    pub incidence_from: f32,
    pub incidence_to: f32,
    pub points: usize,
    pub rmse: f64,
    /// This bin's share of the method's squared error over all translucent points.
    pub share: f64,
}

pub fn incidence(
    ctx: &GpuContext,
    scene: &Scene,
    options: &MethodOptions,
    algos: &[&str],
    seeds: u32,
) -> Result<Vec<IncidenceRow>> {
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let reference = crate::reference::Reference::new(scene);
    let populations = Populations::find(ctx, scene, &gpu_scene, &reference)?;
    let Some((points, exact)) = &populations.translucent else {
        bail!(
            "{}: the camera sees no lit translucent surface",
            scene.source.display()
        );
    };
    let measured = points.measured();
    let bin_of = |i: usize| -> usize {
        let p = points.positions[i].unwrap_or(Vec3::ZERO);
        let to_light = match scene.light.kind {
            LightKind::Directional { direction } => -direction.normalize(),
            LightKind::Spot { position, .. } => (position - p).normalize_or_zero(),
        };
        let c = points.normals[i].dot(to_light).abs();
        BINS.iter().rposition(|&b| c >= b).unwrap_or(0)
    };
    let mut rows = Vec::new();
    for &algo in algos {
        let method = methods::create_for(algo, ctx, scene, &gpu_scene, options)?;
        let pipelines = BufferPipelines::new(ctx, &gpu_scene, method.as_ref())?;
        let mut sq = vec![(0usize, 0.0f64); BINS.len()];
        let mut s = scene.clone();
        for k in 0..seeds.max(1) {
            s.seed = scene.seed.wrapping_add(k);
            let (v, _) = method_visibility(
                ctx,
                &s,
                &gpu_scene,
                method.as_ref(),
                &pipelines,
                points.population,
            )?;
            for &i in &measured {
                let b = bin_of(i);
                let d = v[i] - exact[i];
                sq[b].0 += 3;
                sq[b].1 += d.length_squared() as f64;
            }
        }
        let total: f64 = sq.iter().map(|b| b.1).sum();
        for (b, &(n, e)) in sq.iter().enumerate() {
            rows.push(IncidenceRow {
                algo: algo.to_string(),
                incidence_from: BINS[b],
                incidence_to: BINS.get(b + 1).copied().unwrap_or(1.0),
                points: n / 3 / seeds.max(1) as usize,
                rmse: if n > 0 { (e / n as f64).sqrt() } else { 0.0 },
                share: if total > 0.0 { e / total } else { 0.0 },
            });
        }
    }
    Ok(rows)
}
