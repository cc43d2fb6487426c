//! Particle systems of scene files (`[[particles]]`): a CSV of particles, one a line,
//! `x,y,z,radius[,alpha[,tr,tg,tb]]`, the system's defaults for what a line omits, and a coverage
//! texture (luminance, or alpha where the image has a varying one), a soft disc without one.
//! Malformed lines are refused with the file and line.

use std::path::Path;

use anyhow::{bail, Context as _, Result};
use glam::Vec3;
use serde::Deserialize;

use super::texture::{self, Decoded};
use super::{Particle, ParticleSystem, TextureImage};

/// A scene file's `[[particles]]` table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesFile {
    pub points: String,
    pub texture: Option<String>,
    pub alpha: Option<f32>,
    pub transmission: Option<[f32; 3]>,
    pub albedo: Option<[f32; 3]>,
    /// 0 (default): planar billboards as the paper; 1: depth spread over each particle's sphere
    /// in the shadow passes (against depth slicing).
    pub depth_spread: Option<f32>,
    /// Soft-particle fade distance in world units; default: the mean radius.
    pub soft_fade: Option<f32>,
}

/// Most particles one system may hold.
pub const MAX_PARTICLES: usize = 4_000_000;

/// Reads the CSV `text` of `name`, filling omitted alpha and t from the defaults.
pub fn parse_csv(name: &str, text: &str, alpha: f32, transmission: Vec3) -> Result<Vec<Particle>> {
    let rows = super::csv::rows(
        name,
        text,
        &[4, 5, 8],
        "`x,y,z,radius`, `x,y,z,radius,alpha` or `x,y,z,radius,alpha,tr,tg,tb`",
    )?;
    if rows.len() > MAX_PARTICLES {
        bail!(
            "{name}: {} particles, more than {MAX_PARTICLES}",
            rows.len()
        );
    }
    let mut out = Vec::with_capacity(rows.len());
    for (line, v) in rows {
        if v[3] <= 0.0 {
            bail!("{name}:{line}: the radius {} must be > 0", v[3]);
        }
        let a = v.get(4).copied().unwrap_or(alpha);
        let t = if v.len() == 8 {
            Vec3::new(v[5], v[6], v[7])
        } else {
            transmission
        };
        if !(0.0..=1.0).contains(&a) || t.min_element() < 0.0 || t.max_element() > 1.0 {
            bail!("{name}:{line}: alpha and transmission must lie in [0, 1], found {a} and {t}");
        }
        out.push(Particle {
            center: Vec3::new(v[0], v[1], v[2]),
            radius: v[3],
            alpha: a,
            transmission: t,
        });
    }
    if out.is_empty() {
        bail!("{name}: no particles");
    }
    Ok(out)
}

/// A soft disc: coverage (1 - r^2)^2 inside the unit circle, for systems without a texture.
pub fn soft_disc() -> TextureImage {
    let n = 64u32;
    let coverage: Vec<u8> = (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
            let (dx, dy) = (2.0 * x / n as f32 - 1.0, 2.0 * y / n as f32 - 1.0);
            let r2 = dx * dx + dy * dy;
            let c = if r2 < 1.0 {
                (1.0 - r2) * (1.0 - r2)
            } else {
                0.0
            };
            (c * 255.0 + 0.5) as u8
        })
        .collect();
    texture::coverage_texture(Path::new("soft disc"), (n, n), &coverage)
}

fn unit(scene: &Path, what: &str, v: f32) -> Result<f32> {
    if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
        bail!(
            "{}: `particles.{what}` = {v} must lie in [0, 1]",
            scene.display()
        );
    }
    Ok(v)
}

/// Loads one `[[particles]]` table of scene file `scene` (paths relative to its folder).
pub fn load(scene: &Path, file: &ParticlesFile) -> Result<ParticleSystem> {
    let dir = scene.parent().unwrap_or(Path::new("."));
    let points = dir.join(&file.points);
    let text = std::fs::read_to_string(&points).with_context(|| {
        format!(
            "{}: `particles.points`: cannot read {}",
            scene.display(),
            points.display()
        )
    })?;
    let alpha = unit(scene, "alpha", file.alpha.unwrap_or(1.0))?;
    let t = file.transmission.unwrap_or([0.0; 3]);
    for v in t {
        unit(scene, "transmission", v)?;
    }
    let albedo = file.albedo.unwrap_or([0.8; 3]);
    if albedo.iter().any(|v| !v.is_finite() || *v < 0.0) {
        bail!(
            "{}: `particles.albedo` must be finite and >= 0",
            scene.display()
        );
    }
    let particles = parse_csv(&points.display().to_string(), &text, alpha, Vec3::from(t))?;
    let texture = match &file.texture {
        Some(name) => {
            let path = dir.join(name.replace('\\', "/"));
            let decoded =
                Decoded::open(&path, &format!("{}: `particles.texture`", scene.display()))?;
            let coverage = if decoded.has_varying_alpha() {
                decoded.alpha_coverage()
            } else {
                decoded.mask_coverage(Some('l'))
            };
            texture::coverage_texture(&path, decoded.size(), &coverage)
        }
        None => soft_disc(),
    };
    let depth_spread = unit(scene, "depth_spread", file.depth_spread.unwrap_or(0.0))?;
    let mean_radius = particles.iter().map(|p| p.radius).sum::<f32>() / particles.len() as f32;
    let soft_fade = file.soft_fade.unwrap_or(mean_radius);
    if !(soft_fade.is_finite() && soft_fade >= 0.0) {
        bail!("{}: `particles.soft_fade` must be >= 0", scene.display());
    }
    Ok(ParticleSystem {
        name: points.display().to_string(),
        particles,
        texture,
        albedo: Vec3::from(albedo),
        depth_spread,
        soft_fade,
    })
}
