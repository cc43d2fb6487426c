//! A bounding-volume hierarchy over triangles (binned surface-area heuristic, 12 bins), for the
//! reference ray cast: every hit along a segment, not only the nearest, since the transmittance of
//! translucent layers multiplies.

use glam::Vec3;

/// One triangle with what the ray cast needs at a hit.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    pub a: Vec3,
    pub b: Vec3,
    pub c: Vec3,
    /// Texture coordinates (kit space, v down) at a, b, c.
    pub uv: [[f32; 2]; 3],
    /// Index into the caster table of the scene (materials, then particles).
    pub caster: u32,
}

#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn merge(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }
    /// Slab test against the segment origin + t dir, t in [t0, t1].
    fn hit(&self, origin: Vec3, inv_dir: Vec3, t0: f32, t1: f32) -> bool {
        let a = (self.lo - origin) * inv_dir;
        let b = (self.hi - origin) * inv_dir;
        let near = a.min(b).max_element().max(t0);
        let far = a.max(b).min_element().min(t1);
        near <= far
    }
}

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: first triangle; inner: index of the left child (the right one follows it).
    first: u32,
    /// Triangles in a leaf, 0 for inner nodes.
    count: u32,
}

pub struct Bvh {
    nodes: Vec<Node>,
    pub triangles: Vec<Triangle>,
}

const LEAF_SIZE: usize = 4;
const BINS: usize = 12;

impl Bvh {
    pub fn build(mut triangles: Vec<Triangle>) -> Self {
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_SIZE + 1);
        if triangles.is_empty() {
            return Self { nodes, triangles };
        }
        let centroids: Vec<Vec3> = triangles.iter().map(|t| (t.a + t.b + t.c) / 3.0).collect();
        let mut order: Vec<usize> = (0..triangles.len()).collect();
        nodes.push(Node {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        });
        // (node, first, end) of the ranges still to split.
        let mut stack = vec![(0usize, 0usize, triangles.len())];
        while let Some((node, first, end)) = stack.pop() {
            let mut bounds = Aabb::EMPTY;
            let mut cbounds = Aabb::EMPTY;
            for &i in &order[first..end] {
                let t = &triangles[i];
                bounds.grow(t.a);
                bounds.grow(t.b);
                bounds.grow(t.c);
                cbounds.grow(centroids[i]);
            }
            nodes[node].bounds = bounds;
            let n = end - first;
            let split = (n > LEAF_SIZE)
                .then(|| best_split(&triangles, &centroids, &order[first..end], &cbounds))
                .flatten();
            let Some((axis, position)) = split else {
                nodes[node].first = first as u32;
                nodes[node].count = n as u32;
                continue;
            };
            let mid = first + partition(&mut order[first..end], |&i| centroids[i][axis] < position);
            let mid = if mid == first || mid == end {
                first + n / 2
            } else {
                mid
            };
            let left = nodes.len();
            for _ in 0..2 {
                nodes.push(Node {
                    bounds: Aabb::EMPTY,
                    first: 0,
                    count: 0,
                });
            }
            nodes[node].first = left as u32;
            stack.push((left, first, mid));
            stack.push((left + 1, mid, end));
        }
        let reordered = order.iter().map(|&i| triangles[i]).collect();
        triangles = reordered;
        Self { nodes, triangles }
    }

    /// Calls `visit(triangle, t, barycentrics (u, v))` for every triangle the segment origin + t
    /// dir, t in (t0, t1), crosses; stops early when `visit` returns false.
    pub fn for_each_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        t0: f32,
        t1: f32,
        mut visit: impl FnMut(&Triangle, f32, f32, f32) -> bool,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let inv_dir = Vec3::ONE / dir;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !node.bounds.hit(origin, inv_dir, t0, t1) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first);
                stack.push(node.first + 1);
                continue;
            }
            for tri in &self.triangles[node.first as usize..(node.first + node.count) as usize] {
                if let Some((t, u, v)) = intersect(tri, origin, dir) {
                    if t > t0 && t < t1 && !visit(tri, t, u, v) {
                        return;
                    }
                }
            }
        }
    }
}

fn partition(items: &mut [usize], pred: impl Fn(&usize) -> bool) -> usize {
    let mut k = 0;
    for i in 0..items.len() {
        if pred(&items[i]) {
            items.swap(i, k);
            k += 1;
        }
    }
    k
}

/// The cheapest binned SAH split: (axis, centroid position), or None when a leaf is cheaper.
fn best_split(
    triangles: &[Triangle],
    centroids: &[Vec3],
    range: &[usize],
    cbounds: &Aabb,
) -> Option<(usize, f32)> {
    let mut best: Option<(f32, usize, f32)> = None;
    let extents = cbounds.lo.to_array().into_iter().zip(cbounds.hi.to_array());
    for (axis, (lo, hi)) in extents.enumerate() {
        if hi - lo <= 1e-12 * (hi.abs() + lo.abs() + 1.0) {
            continue;
        }
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        let scale = BINS as f32 / (hi - lo);
        for &i in range {
            let b = (((centroids[i][axis] - lo) * scale) as usize).min(BINS - 1);
            let t = &triangles[i];
            bins[b].0.grow(t.a);
            bins[b].0.grow(t.b);
            bins[b].0.grow(t.c);
            bins[b].1 += 1;
        }
        for split in 1..BINS {
            let (mut left, mut right) = (Aabb::EMPTY, Aabb::EMPTY);
            let (mut nl, mut nr) = (0, 0);
            for (b, (bounds, n)) in bins.iter().enumerate() {
                if *n == 0 {
                    continue;
                }
                if b < split {
                    left.merge(bounds);
                    nl += n;
                } else {
                    right.merge(bounds);
                    nr += n;
                }
            }
            if nl == 0 || nr == 0 {
                continue;
            }
            let cost = left.area() * nl as f32 + right.area() * nr as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, lo + split as f32 / scale));
            }
        }
    }
    let (cost, axis, position) = best?;
    let mut all = Aabb::EMPTY;
    for &i in range {
        all.grow(triangles[i].a);
        all.grow(triangles[i].b);
        all.grow(triangles[i].c);
    }
    // A leaf costs its triangle count; keep splitting while that beats it.
    (cost < all.area() * range.len() as f32).then_some((axis, position))
}

/// Möller-Trumbore, two-sided: (t, u, v) with the hit at a + u (b - a) + v (c - a).
fn intersect(tri: &Triangle, origin: Vec3, dir: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = tri.b - tri.a;
    let e2 = tri.c - tri.a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri.a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) * inv, u, v))
}
