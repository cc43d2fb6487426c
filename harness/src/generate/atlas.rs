//! Game-style content, small: a block world whose every material names one texture atlas
//! (`atlas.png`, 8 x 8 tiles of 16 texels). Grass, dirt and wood tiles are solid; two leaf tiles
//! and a fence tile are binary cut-outs (alpha 0 or 255); the water and glass tiles are partly
//! transparent, and the water and two stained-glass materials also transmit colour. The
//! atlas as a whole has fractional alpha, so only each material's footprint (the tile its UVs
//! cover) can tell a cut-out from a stochastic caster (scene/caster_class.rs).

use std::path::Path;

use anyhow::{Context as _, Result};
use glam::{Vec2, Vec3};

use super::obj_writer::{write_file, ObjBuilder, Pcg};

const TILE: u32 = 16;
const TILES: u32 = 8;
const SIZE: u32 = TILE * TILES;

/// The atlas's tiles, by index (column + 8 row).
#[derive(Clone, Copy)]
enum Tile {
    Grass = 0,
    Dirt = 1,
    Wood = 2,
    Oak = 3,
    Birch = 4,
    Fence = 5,
    Water = 6,
    Glass = 7,
}

/// RGBA of texel (x, y) of `tile`, with `rng` for the leaves' holes.
fn texel(tile: u32, x: u32, y: u32, rng: &mut Pcg) -> [u8; 4] {
    let noise = (rng.next_u32() % 24) as u8;
    match tile {
        0 => [70 + noise, 130 + noise, 50, 255],
        1 => [120 + noise, 85, 55, 255],
        2 => [105 + noise, 75, 45, 255],
        // Leaves: about 55 % covered, in clumps of 2 x 2 texels.
        3 | 4 => {
            let mut clump = Pcg::new(((tile * 977 + x / 2) * 131 + y / 2) as u64);
            let covered = clump.next_u32() % 100 < 55;
            let green = if tile == 3 { 110 } else { 150 };
            [40 + noise, green, 40, if covered { 255 } else { 0 }]
        }
        // Fence: two posts and two rails.
        5 => {
            let post = (2..5).contains(&x) || (11..14).contains(&x);
            let rail = (3..6).contains(&y) || (10..13).contains(&y);
            [140, 110, 70, if post || rail { 255 } else { 0 }]
        }
        // Water: constant partial coverage; glass: less, with a frame.
        6 => [40, 90 + noise, 140, 150],
        7 => {
            let frame = x == 0 || y == 0 || x == TILE - 1 || y == TILE - 1;
            [200, 210, 220, if frame { 255 } else { 200 }]
        }
        // Unused tiles: solid grass, so that mips of the grass tile's edges stay green.
        _ => [70 + noise, 130 + noise, 50, 255],
    }
}

fn atlas() -> Vec<u8> {
    let mut rng = Pcg::new(3);
    let mut out = vec![0u8; (SIZE * SIZE * 4) as usize];
    for y in 0..SIZE {
        for x in 0..SIZE {
            let tile = (y / TILE) * TILES + x / TILE;
            let rgba = texel(tile, x % TILE, y % TILE, &mut rng);
            let i = ((y * SIZE + x) * 4) as usize;
            out[i..i + 4].copy_from_slice(&rgba);
        }
    }
    out
}

/// OBJ uvs (v up) of the corners of `tile`, inset by half a texel so that bilinear taps at the
/// edge stay inside the tile.
fn tile_uvs(tile: Tile) -> [Vec2; 4] {
    let t = tile as u32;
    let (col, row) = ((t % TILES) as f32, (t / TILES) as f32);
    let inset = 0.5 / SIZE as f32;
    let (u0, u1) = (
        col * TILE as f32 / SIZE as f32 + inset,
        (col + 1.0) * TILE as f32 / SIZE as f32 - inset,
    );
    // Row 0 at the top of the image, v = 1.
    let (v1, v0) = (
        1.0 - row * TILE as f32 / SIZE as f32 - inset,
        1.0 - (row + 1.0) * TILE as f32 / SIZE as f32 + inset,
    );
    [
        Vec2::new(u0, v0),
        Vec2::new(u1, v0),
        Vec2::new(u1, v1),
        Vec2::new(u0, v1),
    ]
}

/// A quad a, b, c, d (counter-clockwise from its normal side) showing `tile`.
fn tile_quad(b: &mut ObjBuilder, [a, p, c, d]: [Vec3; 4], tile: Tile) {
    let n = (p - a).cross(d - a);
    let uv = tile_uvs(tile);
    let v: Vec<u32> = [a, p, c, d]
        .iter()
        .zip(uv)
        .map(|(&q, t)| b.vertex(q, n, t))
        .collect();
    b.triangle(v[0], v[1], v[2]);
    b.triangle(v[0], v[2], v[3]);
}

/// A unit-tile-faced box from `lo` to `hi`, every face showing `tile` once.
fn block(b: &mut ObjBuilder, lo: Vec3, hi: Vec3, tile: Tile) {
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let (x0, y0, z0, x1, y1, z1) = (lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    for face in [
        [p(x0, y1, z1), p(x1, y1, z1), p(x1, y1, z0), p(x0, y1, z0)],
        [p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1)],
        [p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1)],
        [p(x1, y0, z0), p(x0, y0, z0), p(x0, y1, z0), p(x1, y1, z0)],
        [p(x1, y0, z1), p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1)],
        [p(x0, y0, z0), p(x0, y0, z1), p(x0, y1, z1), p(x0, y1, z0)],
    ] {
        tile_quad(b, face, tile);
    }
}

const HALF: i32 = 16;
/// The pool's cells: x in [POOL.0, POOL.1), z in [POOL.2, POOL.3).
const POOL: (i32, i32, i32, i32) = (-10, -3, 2, 8);

fn in_pool(x: i32, z: i32) -> bool {
    (POOL.0..POOL.1).contains(&x) && (POOL.2..POOL.3).contains(&z)
}

fn ground(b: &mut ObjBuilder) {
    b.object("ground", "grass");
    for z in -HALF..HALF {
        for x in -HALF..HALF {
            if in_pool(x, z) {
                continue;
            }
            let (x, z) = (x as f32, z as f32);
            let p = |dx: f32, dz: f32| Vec3::new(x + dx, 0.0, z + dz);
            tile_quad(
                b,
                [p(0.0, 1.0), p(1.0, 1.0), p(1.0, 0.0), p(0.0, 0.0)],
                Tile::Grass,
            );
        }
    }
    // The pool: a dirt basin one block deep under a water surface.
    b.object("pool", "dirt");
    let (x0, x1, z0, z1) = (POOL.0 as f32, POOL.1 as f32, POOL.2 as f32, POOL.3 as f32);
    block(
        b,
        Vec3::new(x0, -1.2, z0),
        Vec3::new(x1, -1.0, z1),
        Tile::Dirt,
    );
    b.object("water", "water");
    let y = -0.15;
    let p = |x: f32, z: f32| Vec3::new(x, y, z);
    tile_quad(b, [p(x0, z1), p(x1, z1), p(x1, z0), p(x0, z0)], Tile::Water);
}

fn trees(b: &mut ObjBuilder, rng: &mut Pcg) {
    let mut placed: Vec<Vec2> = Vec::new();
    let mut k = 0;
    while placed.len() < 14 {
        let at = Vec2::new(
            rng.range(-HALF as f32 + 3.0, HALF as f32 - 3.0).floor(),
            rng.range(-HALF as f32 + 3.0, HALF as f32 - 3.0).floor(),
        );
        k += 1;
        let near_pool = at.x > POOL.0 as f32 - 3.0
            && at.x < POOL.1 as f32 + 2.0
            && at.y > POOL.2 as f32 - 3.0
            && at.y < POOL.3 as f32 + 2.0;
        if near_pool || placed.iter().any(|p| p.distance(at) < 5.0) || at.x > 2.0 && at.y < -4.0 {
            assert!(k < 10_000, "tree placement");
            continue;
        }
        placed.push(at);
        let height = 3.0 + (rng.next_u32() % 3) as f32;
        b.object(&format!("trunk_{}", placed.len()), "wood");
        block(
            b,
            Vec3::new(at.x, 0.0, at.y),
            Vec3::new(at.x + 1.0, height, at.y + 1.0),
            Tile::Wood,
        );
        let (material, tile) = if placed.len().is_multiple_of(2) {
            ("leaves_oak", Tile::Oak)
        } else {
            ("leaves_birch", Tile::Birch)
        };
        b.object(&format!("crown_{}", placed.len()), material);
        for dy in 0..2 {
            for dz in -1..=1 {
                for dx in -1..=1 {
                    if dy == 1 && dx != 0 && dz != 0 {
                        continue;
                    }
                    let lo =
                        Vec3::new(at.x + dx as f32, height + dy as f32 - 1.0, at.y + dz as f32);
                    block(b, lo, lo + Vec3::ONE, tile);
                }
            }
        }
    }
}

fn fence(b: &mut ObjBuilder) {
    b.object("fence", "fence");
    for i in -HALF + 1..HALF - 1 {
        let (x, z) = (i as f32, -HALF as f32 + 1.5);
        let p = |dx: f32, y: f32| Vec3::new(x + dx, y, z);
        tile_quad(
            b,
            [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)],
            Tile::Fence,
        );
    }
}

/// A greenhouse, open to the sky: a stone base and walls of stained-glass panes (red and blue).
fn greenhouse(b: &mut ObjBuilder) {
    let (x0, x1, z0, z1) = (5.0, 11.0, -11.0, -6.0);
    b.object("greenhouse_base", "dirt");
    block(
        b,
        Vec3::new(x0, 0.0, z0),
        Vec3::new(x1, 0.3, z1),
        Tile::Dirt,
    );
    let (y0, y1) = (0.3, 3.3);
    let p = Vec3::new;
    b.object("greenhouse_red", "glass_red");
    for x in (x0 as i32)..(x1 as i32) {
        let x = x as f32;
        tile_quad(
            b,
            [
                p(x, y0, z1),
                p(x + 1.0, y0, z1),
                p(x + 1.0, y1, z1),
                p(x, y1, z1),
            ],
            Tile::Glass,
        );
        tile_quad(
            b,
            [
                p(x + 1.0, y0, z0),
                p(x, y0, z0),
                p(x, y1, z0),
                p(x + 1.0, y1, z0),
            ],
            Tile::Glass,
        );
    }
    b.object("greenhouse_blue", "glass_blue");
    for z in (z0 as i32)..(z1 as i32) {
        let z = z as f32;
        tile_quad(
            b,
            [
                p(x1, y0, z + 1.0),
                p(x1, y0, z),
                p(x1, y1, z),
                p(x1, y1, z + 1.0),
            ],
            Tile::Glass,
        );
        tile_quad(
            b,
            [
                p(x0, y0, z),
                p(x0, y0, z + 1.0),
                p(x0, y1, z + 1.0),
                p(x0, y1, z),
            ],
            Tile::Glass,
        );
    }
}

pub fn write(dir: &Path) -> Result<()> {
    let mut b = ObjBuilder::default();
    for (name, body) in [
        ("grass", "Kd 1 1 1\nillum 2"),
        ("dirt", "Kd 1 1 1\nillum 2"),
        ("wood", "Kd 1 1 1\nillum 2"),
        ("leaves_oak", "Kd 1 1 1\nillum 2"),
        ("leaves_birch", "Kd 1 1 1\nillum 2"),
        ("fence", "Kd 1 1 1\nillum 2"),
        ("water", "Kd 1 1 1\nTf 0.45 0.75 0.9\nillum 4"),
        ("glass_red", "Kd 0.1 0.1 0.1\nTf 0.9 0.25 0.2\nillum 4"),
        ("glass_blue", "Kd 0.1 0.1 0.1\nTf 0.2 0.4 0.9\nillum 4"),
    ] {
        b.material(name, &format!("{body}\nmap_Kd atlas.png"));
    }
    let mut rng = Pcg::new(11);
    ground(&mut b);
    trees(&mut b, &mut rng);
    fence(&mut b);
    greenhouse(&mut b);
    let path = dir.join("atlas.png");
    image::save_buffer(&path, &atlas(), SIZE, SIZE, image::ColorType::Rgba8)
        .with_context(|| format!("cannot write {}", path.display()))?;
    b.write(
        dir,
        "atlas",
        &format!(
            "Game-style content: a block world on one texture atlas, {} triangles.\nGenerated by `cssm generate atlas`.",
            b.triangle_count()
        ),
    )?;
    write_file(&dir.join("atlas.toml"), SCENE.as_bytes())
}

const SCENE: &str = r#"# Game-style content: a block world on one 128x128 texture atlas (solid, cut-out and
# translucent tiles). Generated by `cssm generate atlas`.
obj = "atlas.obj"
seed = 1
shadow_map_size = 1024
image_size = [960, 540]
ambient = [0.12, 0.13, 0.15]

[light]
type = "directional"
direction = [0.45, -0.8, 0.35]
color = [1.3, 1.25, 1.15]

[camera]
position = [6.0, 15.0, 21.0]
target = [1.0, 0.0, -4.0]
fov_y_deg = 55
"#;
