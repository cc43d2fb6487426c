//! The exact reference: a CPU ray cast from each receiver point towards the light that multiplies
//! 1 - rho = 1 - (1 - t) alpha over every caster it crosses (eq. 1 per layer, layers multiply),
//! sampling coverage and transmission textures at the hit. It shares no code with the GPU methods (only the scene),
//! so it checks them independently; it is noise-free and exact up to texture filtering (level 0,
//! bilinear, where the GPU's mips follow the light's footprint).
//!
//! Casters: every translucent or opaque triangle, and every particle as the light-facing quad the
//! shadow passes draw (caster_particles.wgsl), so it covers what the harness renders.

pub mod bvh;
pub mod expected;

use glam::{Vec2, Vec3};

use std::sync::Arc;

use crate::scene::{LightKind, Scene, TextureImage};
use bvh::{Bvh, Triangle};

/// What one caster lets through.
struct Caster {
    transmission: Vec3,
    alpha: f32,
    /// Coverage (.r) and per-texel t (.rgb, multiplying `transmission`), read at
    /// uv * transform.xy + transform.zw, repeating or clamped.
    coverage: Option<Arc<TextureImage>>,
    transmission_map: Option<Arc<TextureImage>>,
    transform: [f32; 4],
    clamp: bool,
}

pub struct Reference {
    bvh: Bvh,
    casters: Vec<Caster>,
    light: LightKind,
    /// Ray start offset: a receiver on a surface does not see that surface (world units).
    epsilon: f32,
}

/// Bilinear sample of level 0's rgb at kit uv (v down), repeating or clamped; sRGB texels are
/// decoded before filtering, as the GPU filters an sRGB texture.
fn sample(t: &TextureImage, uv: Vec2, clamp: bool) -> Vec3 {
    let (w, h) = (t.width as i64, t.height as i64);
    let x = uv.x * w as f32 - 0.5;
    let y = uv.y * h as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |i: i64, j: i64| {
        let (i, j) = if clamp {
            (i.clamp(0, w - 1), j.clamp(0, h - 1))
        } else {
            (i.rem_euclid(w), j.rem_euclid(h))
        };
        let p = &t.levels[0][((j * w + i) * 4) as usize..][..3];
        Vec3::from_array(std::array::from_fn(|c| {
            if t.srgb {
                crate::scene::texture::srgb_to_linear(p[c])
            } else {
                p[c] as f32 / 255.0
            }
        }))
    };
    let (i, j) = (x0 as i64, y0 as i64);
    let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
    let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

impl Reference {
    pub fn new(scene: &Scene) -> Self {
        let mut casters: Vec<Caster> = scene
            .materials
            .iter()
            .map(|m| Caster {
                transmission: m.transmission,
                alpha: m.alpha,
                coverage: m.alpha_map.clone(),
                transmission_map: m.transmission_map.as_ref().map(|t| t.texture.clone()),
                transform: m.coverage_transform,
                clamp: m.clamp,
            })
            .collect();
        let mut triangles = Vec::new();
        for mesh in &scene.meshes {
            for tri in mesh.indices.chunks_exact(3) {
                let v = |k: usize| mesh.vertices[tri[k] as usize];
                triangles.push(Triangle {
                    a: Vec3::from(v(0).position),
                    b: Vec3::from(v(1).position),
                    c: Vec3::from(v(2).position),
                    uv: [v(0).uv, v(1).uv, v(2).uv],
                    caster: mesh.material as u32,
                });
            }
        }
        for system in &scene.particles {
            for p in &system.particles {
                let index = casters.len() as u32;
                casters.push(Caster {
                    transmission: p.transmission,
                    alpha: p.alpha,
                    coverage: Some(Arc::new(system.texture.clone())),
                    transmission_map: None,
                    transform: [1.0, 1.0, 0.0, 0.0],
                    clamp: true,
                });
                // The light-facing quad of particle_billboard.wgsl (particle_basis).
                let to_light = match scene.light.kind {
                    LightKind::Directional { direction } => -direction.normalize(),
                    LightKind::Spot { position, .. } => (position - p.center).normalize(),
                };
                let hint = if to_light.y.abs() > 0.99 {
                    Vec3::Z
                } else {
                    Vec3::Y
                };
                let right = hint.cross(to_light).normalize();
                let up = to_light.cross(right);
                let corner = |cx: f32, cy: f32| p.center + p.radius * (right * cx + up * cy);
                let uv = |cx: f32, cy: f32| [0.5 * cx + 0.5, -0.5 * cy + 0.5];
                for (a, b, c) in [
                    ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)),
                    ((-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)),
                ] {
                    triangles.push(Triangle {
                        a: corner(a.0, a.1),
                        b: corner(b.0, b.1),
                        c: corner(c.0, c.1),
                        uv: [uv(a.0, a.1), uv(b.0, b.1), uv(c.0, c.1)],
                        caster: index,
                    });
                }
            }
        }
        let (lo, hi) = scene.bounds();
        Self {
            bvh: Bvh::build(triangles),
            casters,
            light: scene.light.kind,
            epsilon: (hi - lo).max_element().max(1e-3) * 1e-4,
        }
    }

    /// Visibility I / L at `p`: the product of 1 - rho over the casters between p and the light.
    pub fn visibility(&self, p: Vec3) -> Vec3 {
        self.visibility_beyond(p, 0.0)
    }

    /// `visibility`, counting only casters farther than `skip` (world units) from p along the
    /// ray: what a lookup with a depth bias of that size sees.
    pub fn visibility_beyond(&self, p: Vec3, skip: f32) -> Vec3 {
        let (dir, t1) = self.towards_light(p);
        // Every crossing: (distance, caster, coverage, t). A ray through an edge shared by two
        // triangles of one caster (a particle quad's diagonal, a mesh's seam) crosses it once.
        let mut hits: Vec<(f32, u32, f32, Vec3)> = Vec::new();
        let mut opaque = false;
        self.bvh
            .for_each_hit(p, dir, self.epsilon.max(skip), t1, |tri, t, u, v| {
                let caster = &self.casters[tri.caster as usize];
                let w = 1.0 - u - v;
                let uv = Vec2::from(tri.uv[0]) * w
                    + Vec2::from(tri.uv[1]) * u
                    + Vec2::from(tri.uv[2]) * v;
                let uv = uv * Vec2::new(caster.transform[0], caster.transform[1])
                    + Vec2::new(caster.transform[2], caster.transform[3]);
                let mut coverage = caster.alpha;
                if let Some(texture) = &caster.coverage {
                    coverage *= sample(texture, uv, caster.clamp).x;
                }
                let mut transmission = caster.transmission;
                if let Some(texture) = &caster.transmission_map {
                    transmission *= sample(texture, uv, caster.clamp);
                }
                let coverage = coverage.clamp(0.0, 1.0);
                let transmission = transmission.clamp(Vec3::ZERO, Vec3::ONE);
                opaque |= coverage >= 1.0 && transmission.max_element() <= 0.0;
                hits.push((t, tri.caster, coverage, transmission));
                !opaque
            });
        if opaque {
            return Vec3::ZERO;
        }
        hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let same = |a: &(f32, u32, f32, Vec3), b: &(f32, u32, f32, Vec3)| {
            a.1 == b.1 && (a.0 - b.0).abs() <= self.epsilon * 1e-2 * (1.0 + a.0.abs())
        };
        let mut through = Vec3::ONE;
        for (k, hit) in hits.iter().enumerate() {
            if k > 0 && same(&hits[k - 1], hit) {
                continue;
            }
            let rho = (Vec3::ONE - hit.3) * hit.2;
            through *= Vec3::ONE - rho;
        }
        through
    }

    /// The nearest surface along origin + t dir (t > 0): (hit point, caster index), where the
    /// caster index is the material's (or, past the materials, a particle's).
    pub fn first_hit(&self, origin: Vec3, dir: Vec3) -> Option<(Vec3, u32)> {
        let mut best: Option<(f32, u32)> = None;
        self.bvh
            .for_each_hit(origin, dir, 0.0, f32::INFINITY, |tri, t, _, _| {
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, tri.caster));
                }
                true
            });
        best.map(|(t, c)| (origin + dir * t, c))
    }

    /// The unit normal (turned towards the light) of the surface through `p`, found by a short
    /// ray through p along the light; None where no surface passes within 1/1000 of the scene's
    /// extent of p along that ray (p off every surface, or a surface edge-on to the light).
    pub fn surface_normal(&self, p: Vec3) -> Option<Vec3> {
        let (dir, _) = self.towards_light(p);
        let reach = self.epsilon * 10.0;
        let origin = p + dir * reach;
        let mut best: Option<(f32, Vec3)> = None;
        self.bvh
            .for_each_hit(origin, -dir, 0.0, 2.0 * reach, |tri, t, _, _| {
                let miss = (t - reach).abs();
                if best.is_none_or(|(b, _)| miss < b) {
                    best = Some((miss, (tri.b - tri.a).cross(tri.c - tri.a)));
                }
                true
            });
        let n = best?.1.normalize_or_zero();
        (n != Vec3::ZERO).then(|| if n.dot(dir) < 0.0 { -n } else { n })
    }

    /// The casters the ray from `p` to the light crosses, nearest the receiver first.
    pub fn casters_towards_light(&self, p: Vec3) -> Vec<u32> {
        let (dir, t1) = self.towards_light(p);
        let mut hits = Vec::new();
        self.bvh
            .for_each_hit(p, dir, self.epsilon, t1, |tri, t, _, _| {
                hits.push((t, tri.caster));
                true
            });
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        hits.into_iter().map(|(_, c)| c).collect()
    }

    fn towards_light(&self, p: Vec3) -> (Vec3, f32) {
        match self.light {
            LightKind::Directional { direction } => (-direction.normalize(), f32::INFINITY),
            LightKind::Spot { position, .. } => {
                let d = position - p;
                (d.normalize_or(Vec3::Y), d.length())
            }
        }
    }

    /// `visibility` at every point, on all cores.
    pub fn visibility_many(&self, points: &[Vec3]) -> Vec<Vec3> {
        let threads = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(2);
        let chunk = points.len().div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            let handles: Vec<_> = points
                .chunks(chunk)
                .map(|part| {
                    scope
                        .spawn(move || part.iter().map(|&p| self.visibility(p)).collect::<Vec<_>>())
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("reference thread"))
                .collect()
        })
    }
}
