//! What the generators share: an OBJ + MTL builder, file and mask writers, a small PRNG, all
//! deterministic, so a committed scene can be checked against its generator byte for byte.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context as _, Result};
use glam::{Vec2, Vec3};

/// A material line block for the MTL.
pub struct Mtl {
    pub name: &'static str,
    pub body: String,
}

/// Builds one OBJ: vertices with normals and uvs (one index for all three), objects with their
/// material, and the MTL beside it.
#[derive(Default)]
pub struct ObjBuilder {
    vertices: Vec<(Vec3, Vec3, Vec2)>,
    /// (object name, material, triangles as vertex indices).
    objects: Vec<(String, String, Vec<[u32; 3]>)>,
    materials: Vec<Mtl>,
}

impl ObjBuilder {
    pub fn material(&mut self, name: &'static str, body: &str) {
        self.materials.push(Mtl {
            name,
            body: body.to_string(),
        });
    }

    /// Starts a new object drawn with `material`.
    pub fn object(&mut self, name: &str, material: &str) {
        self.objects
            .push((name.to_string(), material.to_string(), Vec::new()));
    }

    pub fn vertex(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.vertices.push((p, n.normalize_or(Vec3::Y), uv));
        (self.vertices.len() - 1) as u32
    }

    pub fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.objects
            .last_mut()
            .expect("object() first")
            .2
            .push([a, b, c]);
    }

    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.2.len()).sum()
    }

    /// A flat quad a, b, c, d (counter-clockwise seen from its normal side) with uvs (0,0),
    /// (1,0), (1,1), (0,1) times `uv_scale`.
    pub fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, uv_scale: Vec2) {
        let n = (b - a).cross(d - a);
        let i = [
            self.vertex(a, n, Vec2::new(0.0, 0.0)),
            self.vertex(b, n, Vec2::new(uv_scale.x, 0.0)),
            self.vertex(c, n, uv_scale),
            self.vertex(d, n, Vec2::new(0.0, uv_scale.y)),
        ];
        self.triangle(i[0], i[1], i[2]);
        self.triangle(i[0], i[2], i[3]);
    }

    /// A horizontal rectangle at height y over [x0, x1] x [z0, z1], facing up.
    pub fn horizontal(&mut self, x0: f32, x1: f32, y: f32, z0: f32, z1: f32) {
        self.quad(
            Vec3::new(x0, y, z1),
            Vec3::new(x1, y, z1),
            Vec3::new(x1, y, z0),
            Vec3::new(x0, y, z0),
            Vec2::ONE,
        );
    }

    /// An axis-aligned box (six outward faces).
    pub fn cuboid(&mut self, lo: Vec3, hi: Vec3) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { hi.x } else { lo.x },
                if y { hi.y } else { lo.y },
                if z { hi.z } else { lo.z },
            )
        };
        let (f, t) = (false, true);
        self.quad(p(f, t, t), p(t, t, t), p(t, t, f), p(f, t, f), Vec2::ONE); // top
        self.quad(p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t), Vec2::ONE); // bottom
        self.quad(p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t), Vec2::ONE); // +z
        self.quad(p(t, f, f), p(f, f, f), p(f, t, f), p(t, t, f), Vec2::ONE); // -z
        self.quad(p(t, f, t), p(t, f, f), p(t, t, f), p(t, t, t), Vec2::ONE); // +x
        self.quad(p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f), Vec2::ONE); // -x
    }

    /// A surface of revolution about the vertical axis through `base`: `profile` is (radius,
    /// height) from bottom to top, `segments` around; with a disc at the bottom when `closed`.
    pub fn lathe(&mut self, base: Vec3, profile: &[(f32, f32)], segments: u32, closed: bool) {
        let rings: Vec<Vec<u32>> = profile
            .iter()
            .enumerate()
            .map(|(k, &(r, h))| {
                // Normal of the profile: perpendicular to its local slope.
                let (r0, h0) = profile[k.saturating_sub(1)];
                let (r1, h1) = profile[(k + 1).min(profile.len() - 1)];
                let (dr, dh) = (r1 - r0, h1 - h0);
                (0..=segments)
                    .map(|s| {
                        let a = s as f32 / segments as f32 * std::f32::consts::TAU;
                        let (sin, cos) = a.sin_cos();
                        let n = Vec3::new(dh * cos, -dr, dh * sin);
                        self.vertex(
                            base + Vec3::new(r * cos, h, r * sin),
                            n,
                            Vec2::new(s as f32 / segments as f32, k as f32 / profile.len() as f32),
                        )
                    })
                    .collect()
            })
            .collect();
        for k in 0..rings.len() - 1 {
            for s in 0..segments as usize {
                let (a, b) = (rings[k][s], rings[k][s + 1]);
                let (c, d) = (rings[k + 1][s + 1], rings[k + 1][s]);
                self.triangle(a, d, c);
                self.triangle(a, c, b);
            }
        }
        if closed {
            let centre = self.vertex(
                base + Vec3::new(0.0, profile[0].1, 0.0),
                Vec3::NEG_Y,
                Vec2::ZERO,
            );
            for s in 0..segments as usize {
                self.triangle(centre, rings[0][s + 1], rings[0][s]);
            }
        }
    }

    /// Writes `<stem>.obj` and `<stem>.mtl` into `dir`.
    pub fn write(&self, dir: &Path, stem: &str, header: &str) -> Result<()> {
        let mut obj = String::new();
        for line in header.lines() {
            writeln!(obj, "# {line}").unwrap();
        }
        writeln!(obj, "mtllib {stem}.mtl").unwrap();
        for (p, _, _) in &self.vertices {
            writeln!(obj, "v {} {} {}", num(p.x), num(p.y), num(p.z)).unwrap();
        }
        for (_, n, _) in &self.vertices {
            writeln!(obj, "vn {} {} {}", num(n.x), num(n.y), num(n.z)).unwrap();
        }
        for (_, _, uv) in &self.vertices {
            writeln!(obj, "vt {} {}", num(uv.x), num(uv.y)).unwrap();
        }
        for (name, material, triangles) in &self.objects {
            writeln!(obj, "o {name}\nusemtl {material}").unwrap();
            for t in triangles {
                let [a, b, c] = t.map(|i| i + 1);
                writeln!(obj, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}").unwrap();
            }
        }
        let mut mtl = String::new();
        for line in header.lines() {
            writeln!(mtl, "# {line}").unwrap();
        }
        for m in &self.materials {
            writeln!(mtl, "\nnewmtl {}\n{}", m.name, m.body.trim_end()).unwrap();
        }
        write_file(&dir.join(format!("{stem}.obj")), obj.as_bytes())?;
        write_file(&dir.join(format!("{stem}.mtl")), mtl.as_bytes())
    }
}

/// A number with at most 5 decimals and no trailing zeros (compact, deterministic files).
fn num(v: f32) -> String {
    let s = format!("{:.5}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Writes a single-channel PNG (coverage masks).
pub fn write_mask(path: &Path, w: u32, h: u32, data: &[u8]) -> Result<()> {
    image::save_buffer(path, data, w, h, image::ColorType::L8)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// A small deterministic generator (PCG32), so generated scenes are the same on every machine.
pub struct Pcg(u64);

impl Pcg {
    pub fn new(seed: u64) -> Self {
        Self(
            seed.wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407),
        )
    }
    pub fn next_u32(&mut self) -> u32 {
        let old = self.0;
        self.0 = old
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * (self.next_u32() >> 8) as f32 / 16_777_216.0
    }
}
