//! Figure 7 stand-in: a game-like outdoor scene of about a million triangles. Rolling terrain (a
//! 500 x 500 height field), a village of opaque houses each with a coloured glass canopy, and a
//! forest of trees whose crowns are crossed leaf cards with a cut-out coverage texture. Two scene
//! files: a typical third-person view, and the worst view for CSSM2 (everything in view in
//! shadow, under the forest canopy), as the paper measured both.

use std::path::Path;

use anyhow::Result;
use glam::{Vec2, Vec3};

use super::obj_writer::{write_file, write_mask, ObjBuilder, Pcg};

const CELLS: u32 = 500;
/// Terrain side in metres.
const SIDE: f32 = 400.0;
const TREES: u32 = 13000;
const HOUSES: u32 = 120;

fn height(x: f32, z: f32) -> f32 {
    3.0 * (x / 37.0).sin() * (z / 29.0).cos() + 1.5 * ((x + z) / 17.0).sin()
}

fn terrain(b: &mut ObjBuilder) {
    b.object("terrain", "grass");
    let step = SIDE / CELLS as f32;
    let n = CELLS + 1;
    let mut first = 0;
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (-SIDE / 2.0 + i as f32 * step, -SIDE / 2.0 + j as f32 * step);
            let e = 0.5;
            let normal = Vec3::new(
                height(x - e, z) - height(x + e, z),
                2.0 * e,
                height(x, z - e) - height(x, z + e),
            );
            let v = b.vertex(
                Vec3::new(x, height(x, z), z),
                normal,
                Vec2::new(x / 8.0, z / 8.0),
            );
            if i == 0 && j == 0 {
                first = v;
            }
        }
    }
    for j in 0..CELLS {
        for i in 0..CELLS {
            let v = |di: u32, dj: u32| first + (j + dj) * n + (i + di);
            b.triangle(v(0, 0), v(0, 1), v(1, 1));
            b.triangle(v(0, 0), v(1, 1), v(1, 0));
        }
    }
}

/// Clearings: houses stand on a 10 x 12 grid of lots in the middle of the map.
fn house_lot(k: u32) -> Vec2 {
    Vec2::new(
        -75.0 + (k % 10) as f32 * 16.0,
        -90.0 + (k / 10) as f32 * 16.0,
    )
}

fn houses(b: &mut ObjBuilder, rng: &mut Pcg) {
    let colours = ["glass_red", "glass_green", "glass_blue", "glass_amber"];
    for k in 0..HOUSES {
        let c = house_lot(k);
        let y = height(c.x, c.y) - 0.5;
        b.object(&format!("house_{k}"), "plaster");
        b.cuboid(
            Vec3::new(c.x - 4.0, y, c.y - 3.0),
            Vec3::new(c.x + 4.0, y + 5.0, c.y + 3.0),
        );
        b.object(&format!("roof_{k}"), "tiles");
        let (l, r) = (
            Vec3::new(c.x - 4.3, y + 5.0, c.y - 3.3),
            Vec3::new(c.x + 4.3, y + 5.0, c.y - 3.3),
        );
        let (l2, r2) = (
            Vec3::new(c.x - 4.3, y + 5.0, c.y + 3.3),
            Vec3::new(c.x + 4.3, y + 5.0, c.y + 3.3),
        );
        let (rl, rr) = (
            Vec3::new(c.x - 4.3, y + 7.5, c.y),
            Vec3::new(c.x + 4.3, y + 7.5, c.y),
        );
        b.quad(l, r, rr, rl, Vec2::ONE);
        b.quad(r2, l2, rl, rr, Vec2::ONE);
        // A coloured glass canopy on four posts beside the house.
        let glass = colours[(rng.next_u32() % 4) as usize];
        b.object(&format!("canopy_{k}"), glass);
        let top = y + 3.2;
        b.horizontal(c.x + 4.0, c.x + 7.5, top, c.y - 2.5, c.y + 2.5);
        b.object(&format!("posts_{k}"), "wood");
        for (px, pz) in [(7.3, -2.3), (7.3, 2.3)] {
            b.cuboid(
                Vec3::new(c.x + px - 0.1, y, c.y + pz - 0.1),
                Vec3::new(c.x + px + 0.1, top, c.y + pz + 0.1),
            );
        }
    }
}

fn inside_village(x: f32, z: f32) -> bool {
    (-82.0..=82.0).contains(&x) && (-97.0..=100.0).contains(&z)
}

fn trees(b: &mut ObjBuilder, rng: &mut Pcg) {
    b.object("trunks", "bark");
    let mut crowns = Vec::new();
    let mut planted = 0;
    while planted < TREES {
        let (x, z) = (rng.range(-195.0, 195.0), rng.range(-195.0, 195.0));
        if inside_village(x, z) {
            continue;
        }
        planted += 1;
        let y = height(x, z) - 0.2;
        let tall = rng.range(7.0, 12.0);
        let profile = [(0.35, 0.0), (0.25, tall * 0.5), (0.15, tall)];
        b.lathe(Vec3::new(x, y, z), &profile, 6, false);
        crowns.push((
            Vec3::new(x, y + tall * 0.62, z),
            tall * 0.35,
            rng.range(0.0, std::f32::consts::PI),
        ));
    }
    // Crowns: 8 crossed leaf cards at two heights, each card a 2:1 cut-out quad.
    b.object("leaves", "leaves");
    for (c, r, turn) in crowns {
        for level in 0..2 {
            let cy = c.y + (level as f32 - 0.5) * r * 0.8;
            for k in 0..4 {
                let a = turn + k as f32 * std::f32::consts::FRAC_PI_4;
                let d = Vec3::new(a.cos(), 0.0, a.sin()) * r;
                let h = Vec3::new(0.0, r * 0.55, 0.0);
                let centre = Vec3::new(c.x, cy, c.z);
                b.quad(
                    centre - d - h,
                    centre + d - h,
                    centre + d + h,
                    centre - d + h,
                    Vec2::new(2.0, 1.0),
                );
            }
        }
    }
}

/// Leaf clusters: ellipses on a grid, about half the texels covered.
fn leaf_mask() -> Vec<u8> {
    let size = 128;
    (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f32, (i / size) as f32);
            let (cx, cy) = (
                (x / 16.0).floor() * 16.0 + 8.0,
                (y / 16.0).floor() * 16.0 + 8.0,
            );
            let (dx, dy) = ((x - cx) / 7.5, (y - cy) / 5.0);
            if dx * dx + dy * dy < 1.0 {
                255
            } else {
                0
            }
        })
        .collect()
}

pub fn write(dir: &Path) -> Result<()> {
    let mut b = ObjBuilder::default();
    b.material("grass", "Kd 0.32 0.45 0.2\nillum 2");
    b.material("plaster", "Kd 0.8 0.76 0.68\nillum 2");
    b.material("tiles", "Kd 0.55 0.22 0.15\nillum 2");
    b.material("wood", "Kd 0.4 0.28 0.18\nillum 2");
    b.material("bark", "Kd 0.3 0.22 0.15\nillum 2");
    b.material("leaves", "Kd 0.2 0.42 0.12\nillum 2\nmap_d leaves.png");
    for (name, t) in [
        ("glass_red", [0.9, 0.15, 0.1]),
        ("glass_green", [0.2, 0.85, 0.25]),
        ("glass_blue", [0.15, 0.3, 0.9]),
        ("glass_amber", [0.95, 0.6, 0.1]),
    ] {
        b.material(
            name,
            &format!("Kd 0.03 0.03 0.03\nTf {} {} {}\nillum 4", t[0], t[1], t[2]),
        );
    }
    let mut rng = Pcg::new(7);
    terrain(&mut b);
    houses(&mut b, &mut rng);
    trees(&mut b, &mut rng);
    write_mask(&dir.join("leaves.png"), 128, 128, &leaf_mask())?;
    b.write(
        dir,
        "game",
        &format!(
            "Figure 7 stand-in (McGuire & Enderton 2011): {} triangles of terrain, houses, glass, trees.\nGenerated by `cssm generate game`.",
            b.triangle_count()
        ),
    )?;
    write_file(
        &dir.join("game.toml"),
        scene("typical view", [40.0, 45.0, -170.0], [0.0, 0.0, -60.0]).as_bytes(),
    )?;
    write_file(
        &dir.join("game_worst.toml"),
        scene(
            "worst view for CSSM2: under the forest canopy, everything in view in shadow",
            [150.0, 4.0, 150.0],
            [130.0, 0.5, 130.0],
        )
        .as_bytes(),
    )
}

fn scene(view: &str, position: [f32; 3], target: [f32; 3]) -> String {
    format!(
        r#"# Figure 7 stand-in (McGuire & Enderton 2011), {view}. Generated by `cssm generate game`.
obj = "game.obj"
seed = 1
shadow_map_size = 2048
image_size = [1920, 1080]
ambient = [0.12, 0.13, 0.15]

[light]
type = "directional"
direction = [0.5, -0.7071, 0.5]
color = [1.4, 1.35, 1.25]

[camera]
position = [{}, {}, {}]
target = [{}, {}, {}]
fov_y_deg = 60
"#,
        position[0], position[1], position[2], target[0], target[1], target[2]
    )
}
