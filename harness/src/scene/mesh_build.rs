//! What every loader does to a triangle list before it becomes a `Mesh`: zero-area triangles
//! dropped (they cast nothing and give NaN normals), faceted normals where the file has none.

use glam::Vec3;

use super::Vertex;

/// `indices` without its zero-area triangles, and how many were dropped. A triangle is
/// degenerate when its cross product is below 1e-7 of its longest edge squared (scale-free, so
/// a millimetre model and a kilometre one drop the same slivers).
pub fn drop_degenerate(vertices: &[Vertex], indices: &[u32]) -> (Vec<u32>, usize) {
    let mut kept = Vec::with_capacity(indices.len());
    let mut dropped = 0;
    for tri in indices.chunks_exact(3) {
        let p = |k: usize| Vec3::from(vertices[tri[k] as usize].position);
        let (pa, pb, pc) = (p(0), p(1), p(2));
        let cross = (pb - pa).cross(pc - pa);
        let scale = (pb - pa)
            .length_squared()
            .max((pc - pa).length_squared())
            .max(f32::MIN_POSITIVE);
        if cross.length_squared() <= 1e-14 * scale * scale {
            dropped += 1;
            continue;
        }
        kept.extend_from_slice(tri);
    }
    (kept, dropped)
}

/// Faceted geometry for meshes without normals: each triangle gets its own three vertices carrying
/// the face normal (averaging across shared corners would round a box's edges).
pub fn flat_shaded(vertices: &[Vertex], indices: &[u32]) -> (Vec<Vertex>, Vec<u32>) {
    let mut out = Vec::with_capacity(indices.len());
    for tri in indices.chunks_exact(3) {
        let p: Vec<Vec3> = tri
            .iter()
            .map(|&i| Vec3::from(vertices[i as usize].position))
            .collect();
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or(Vec3::Y);
        for &i in tri {
            let mut v = vertices[i as usize];
            v.normal = n.into();
            out.push(v);
        }
    }
    let indices = (0..out.len() as u32).collect();
    (out, indices)
}
