//! The per-material plan's classification (caster_class.rs says what the classes mean): each
//! material's class from the level-0 coverage texels its own triangles' UVs cover, one
//! summed-area table per texture so that each triangle costs one query.

use std::collections::HashMap;
use std::sync::Arc;

use super::caster_class::CasterClass;
use super::{Material, Mesh, Scene, TextureImage};

/// Classifies every material of `scene` from its own meshes' UVs (sets
/// `Material::footprint_class`; `Material::caster_class` reads it, after a class forced by the
/// scene file).
pub fn classify(scene: &mut Scene) {
    let mut texels: HashMap<*const TextureImage, CoverageTexels> = HashMap::new();
    let classes: Vec<CasterClass> = (0..scene.materials.len())
        .map(|i| {
            let meshes = scene.meshes.iter().filter(|mesh| mesh.material == i);
            class_of(&scene.materials[i], meshes, &mut texels)
        })
        .collect();
    for (m, class) in scene.materials.iter_mut().zip(classes) {
        m.footprint_class = Some(class);
    }
}

fn class_of<'a>(
    m: &Material,
    meshes: impl Iterator<Item = &'a Mesh>,
    cache: &mut HashMap<*const TextureImage, CoverageTexels>,
) -> CasterClass {
    if !m.is_translucent() {
        return CasterClass::Opaque;
    }
    if m.transmission.max_element() > 0.0 || m.alpha < 1.0 {
        return CasterClass::Stochastic;
    }
    let Some(map) = &m.alpha_map else {
        return CasterClass::Opaque;
    };
    let texels = cache
        .entry(Arc::as_ptr(map))
        .or_insert_with(|| CoverageTexels::of(map));
    let [su, sv, ou, ov] = m.coverage_transform;
    let size = glam::Vec2::new(map.width as f32, map.height as f32);
    let mut holes = false;
    for mesh in meshes {
        for tri in mesh.indices.chunks_exact(3) {
            let uv = |k: usize| {
                let t = glam::Vec2::from(mesh.vertices[tri[k] as usize].uv);
                (t * glam::Vec2::new(su, sv) + glam::Vec2::new(ou, ov)) * size
            };
            let (a, b, c) = (uv(0), uv(1), uv(2));
            let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
            if texels.fractional.any_in(lo, hi, m.clamp) {
                return CasterClass::Stochastic;
            }
            holes = holes || texels.holes.any_in(lo, hi, m.clamp);
        }
    }
    if holes {
        CasterClass::Cutout
    } else {
        // Fully covered wherever sampled (one atlas tile of an otherwise cut-out texture).
        CasterClass::Opaque
    }
}

/// Level 0's fractional texels (coverage strictly between 0 and 255) and holes (0).
struct CoverageTexels {
    fractional: TexelCount,
    holes: TexelCount,
}

impl CoverageTexels {
    fn of(texture: &TextureImage) -> Self {
        let level = &texture.levels[0];
        Self {
            fractional: TexelCount::of(texture, |i| level[i * 4] != 0 && level[i * 4] != 255),
            holes: TexelCount::of(texture, |i| level[i * 4] == 0),
        }
    }
}

/// A summed-area table of the texels of level 0 that satisfy a predicate, so that each
/// triangle's footprint is one O(1) query. Empty when no texel does.
pub struct TexelCount {
    width: i64,
    height: i64,
    /// (width + 1) x (height + 1) prefix counts; empty when the count is 0 everywhere.
    sums: Vec<u32>,
}

impl TexelCount {
    /// `counted(i)` for texel i = row * width + column.
    pub fn of(texture: &TextureImage, counted: impl Fn(usize) -> bool) -> Self {
        let (w, h) = (texture.width as usize, texture.height as usize);
        let mut out = Self {
            width: w as i64,
            height: h as i64,
            sums: Vec::new(),
        };
        if !(0..w * h).any(&counted) {
            return out;
        }
        let mut sums = vec![0u32; (w + 1) * (h + 1)];
        for j in 0..h {
            let mut row = 0u32;
            for i in 0..w {
                row += counted(j * w + i) as u32;
                sums[(j + 1) * (w + 1) + i + 1] = sums[j * (w + 1) + i + 1] + row;
            }
        }
        out.sums = sums;
        out
    }

    /// Counted texels in texels [i0, i1) x [j0, j1), all inside the texture.
    fn count(&self, i0: i64, i1: i64, j0: i64, j1: i64) -> u32 {
        let at = |i: i64, j: i64| self.sums[(j * (self.width + 1) + i) as usize];
        at(i1, j1) + at(i0, j0) - at(i0, j1) - at(i1, j0)
    }

    /// Whether a counted texel lies under the box from `lo` to `hi` (texel coordinates; the
    /// texels whose interiors it meets), wrapping (repeat) or clamped to the edge.
    pub fn any_in(&self, lo: glam::Vec2, hi: glam::Vec2, clamp: bool) -> bool {
        if self.sums.is_empty() {
            return false;
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return true;
        }
        let span = |lo: f32, hi: f32, n: i64| -> Vec<(i64, i64)> {
            let first = lo.floor() as i64;
            let last = (hi.ceil() as i64 - 1).max(first);
            if clamp {
                return vec![(first.clamp(0, n - 1), last.clamp(0, n - 1) + 1)];
            }
            if last - first + 1 >= n {
                return vec![(0, n)];
            }
            let (a, b) = (first.rem_euclid(n), last.rem_euclid(n));
            if a <= b {
                vec![(a, b + 1)]
            } else {
                vec![(a, n), (0, b + 1)]
            }
        };
        let columns = span(lo.x, hi.x, self.width);
        let rows = span(lo.y, hi.y, self.height);
        columns
            .iter()
            .any(|&(i0, i1)| rows.iter().any(|&(j0, j1)| self.count(i0, i1, j0, j1) > 0))
    }
}

/// The load summary's part on the plan: each class with its materials' names.
pub fn summary(materials: &[Material]) -> String {
    let mut parts = Vec::new();
    for class in [
        CasterClass::Opaque,
        CasterClass::Cutout,
        CasterClass::Stochastic,
    ] {
        let names: Vec<&str> = materials
            .iter()
            .filter(|m| m.caster_class() == class)
            .map(|m| m.name.as_str())
            .collect();
        if names.is_empty() {
            continue;
        }
        let list = if class == CasterClass::Opaque {
            String::new()
        } else {
            const SHOWN: usize = 12;
            let more = names.len().saturating_sub(SHOWN);
            let mut list = names[..names.len().min(SHOWN)].join(", ");
            if more > 0 {
                list.push_str(&format!(" and {more} more"));
            }
            format!(" ({list})")
        };
        parts.push(format!("{} {}{list}", names.len(), class.label()));
    }
    parts.join(", ")
}
