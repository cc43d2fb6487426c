//! One stress cell: its parameters, and its scene on disk: an opaque floor and box and a stack of translucent
//! sheets, with the receivers whose exact visibility is known.

use std::path::Path;

use anyhow::Result;
use glam::Vec3;

use crate::generate::obj_writer::{write_file, ObjBuilder};
use crate::receivers::probe::ProbePoint;

/// One cell's parameters.
#[derive(Clone, Debug)]
pub struct Cell {
    pub algo: &'static str,
    pub format: wgpu::TextureFormat,
    pub map: u32,
    /// Light elevation above the floor, degrees.
    pub elevation_deg: f32,
    /// A spot light (perspective depth) instead of a directional one.
    pub spot: bool,
    pub sheets: u32,
    pub gap: f32,
    /// Per-sheet transmission and coverage; None: sheets whose product over the stack is
    /// STACK_T (t = STACK_T^(1 / sheets), alpha 1).
    pub sheet_material: Option<(f32, f32)>,
    /// Floor side (world units); the features (box, sheets) are about 1.
    pub extent: f32,
    /// Where the scene sits: every coordinate offset by this along x and z.
    pub offset: f32,
    /// The scene's constant depth bias (`[shadow] depth_bias`, light-depth units); None: the
    /// method's default (`methods::default_depth_bias`).
    pub depth_bias: Option<f32>,
}

/// The whole stack's transmission in the base cell.
pub const STACK_T: [f32; 3] = [0.5, 0.3, 0.2];

impl Default for Cell {
    fn default() -> Self {
        Self {
            algo: "cssm2",
            format: wgpu::TextureFormat::Rgba16Float,
            map: 2048,
            elevation_deg: 60.0,
            spot: false,
            sheets: 16,
            gap: 0.01,
            sheet_material: None,
            extent: 20.0,
            offset: 0.0,
            depth_bias: None,
        }
    }
}

pub struct Receiver {
    pub point: ProbePoint,
    /// Exact visibility, or None: take the reference's.
    pub exact: Option<Vec3>,
    pub kind: Kind,
}

#[derive(Clone, Copy, PartialEq)]
pub enum Kind {
    Lit,
    Blocked,
    InsideStack,
    UnderStack,
}

pub fn light_direction(cell: &Cell) -> Vec3 {
    let e = cell.elevation_deg.to_radians();
    Vec3::new(e.cos(), -e.sin(), 0.0).normalize()
}

/// Writes the cell's scene into `dir` and returns its receivers.
pub fn write_scene(cell: &Cell, dir: &Path) -> Result<Vec<Receiver>> {
    let o = Vec3::new(cell.offset, 0.0, cell.offset);
    let d = light_direction(cell);
    let cot = d.x / -d.y;
    let (t, alpha) = cell.sheet_material.unwrap_or((f32::NAN, 1.0));
    let per_sheet: Vec3 = if t.is_nan() {
        Vec3::from(STACK_T).powf(1.0 / cell.sheets.max(1) as f32)
    } else {
        Vec3::splat(t)
    };
    let mut b = ObjBuilder::default();
    b.material("floor", "Kd 0.8 0.8 0.8");
    b.material("box", "Kd 0.5 0.4 0.3");
    let sheet_mtl = format!(
        "Kd 0.1 0.1 0.1\nillum 4\nTf {:e} {:e} {:e}\nd {:e}",
        per_sheet.x, per_sheet.y, per_sheet.z, alpha
    );
    b.material("sheet", &sheet_mtl);
    let half = cell.extent * 0.5;
    b.object("floor", "floor");
    b.horizontal(o.x - half, o.x + half, 0.0, o.z - half, o.z + half);
    // The box: 1 x 1 x 1, standing on the floor (contact), left of the centre.
    let (box_lo, box_hi) = (
        o + Vec3::new(-3.0, 0.0, -0.5),
        o + Vec3::new(-2.0, 1.0, 0.5),
    );
    b.object("box", "box");
    b.cuboid(box_lo, box_hi);
    // The stack: sheets from y = 1 up, wide enough along the light that every receiver on the
    // line through its centre C along the light sees every sheet above it.
    let height = cell.gap * cell.sheets.saturating_sub(1) as f32;
    let (cx, cy) = (2.0, 1.0 + 0.5 * height);
    let (sx0, sx1) = (cx - 1.0 - 0.5 * height * cot, cx + 1.0 + 0.5 * height * cot);
    b.object("sheets", "sheet");
    for k in 0..cell.sheets {
        let y = 1.0 + k as f32 * cell.gap;
        b.horizontal(o.x + sx0, o.x + sx1, y, o.z - 1.0, o.z + 1.0);
    }
    b.write(dir, "stress", "cssm stress cell")?;
    let light = if cell.spot {
        let centre = o + Vec3::new(0.0, 0.5, 0.0);
        let position = centre - d * (cell.extent * 0.75);
        format!(
            "type = \"spot\"\nposition = [{}, {}, {}]\ndirection = [{}, {}, {}]\ncone_angle_deg = 100",
            position.x, position.y, position.z, d.x, d.y, d.z
        )
    } else {
        format!(
            "type = \"directional\"\ndirection = [{}, {}, {}]",
            d.x, d.y, d.z
        )
    };
    let bias = cell
        .depth_bias
        .map(|b| format!("\n[shadow]\ndepth_bias = {b:e}\n"))
        .unwrap_or_default();
    let toml = format!(
        "obj = \"stress.obj\"\nseed = 1\nshadow_map_size = {}\nimage_size = [64, 36]\n\n[light]\n{light}\n\n[camera]\nposition = [{}, 10.0, {}]\ntarget = [{}, 0.0, {}]\n{bias}",
        cell.map,
        o.x,
        o.z + 10.0,
        o.x,
        o.z
    );
    write_file(&dir.join("stress.toml"), toml.as_bytes())?;

    let up = Some(Vec3::Y);
    let at = |p: Vec3| ProbePoint {
        position: p,
        normal: up,
    };
    let mut receivers = Vec::new();
    // Directly lit: the open floor beside everything, and the box's top.
    for k in 0..6 {
        let x = -0.4 * half + 0.16 * half * k as f32;
        for z in [-0.35 * half, 0.35 * half] {
            receivers.push(Receiver {
                point: at(o + Vec3::new(x, 0.0, z)),
                exact: Some(Vec3::ONE),
                kind: Kind::Lit,
            });
        }
    }
    receivers.push(Receiver {
        point: at(o + Vec3::new(-2.5, 1.0, 0.0)),
        exact: None,
        kind: Kind::Lit,
    });
    // Behind the box: under it (contact), at its base in its shadow, and in the middle of its
    // shadow where that is at least 0.2 long (20 texels of the base map: beyond the filter).
    let mut behind = vec![-2.5, -1.98];
    if 0.5 * cot >= 0.2 && 0.5 * cot < half - 2.5 {
        behind.push(-2.0 + 0.5 * cot);
    }
    for x in behind {
        receivers.push(Receiver {
            point: at(o + Vec3::new(x, 0.0, 0.0)),
            exact: None,
            kind: Kind::Blocked,
        });
    }
    // On the line through C along the light: on sheets 0, k/2 and the top one (each sees the
    // sheets above it), and on the floor (it sees them all) where the line meets the floor.
    let on_line = |y: f32| o + Vec3::new(cx + (cy - y) * cot, y, 0.0);
    let mut ks = vec![0, cell.sheets / 2, cell.sheets.saturating_sub(1)];
    ks.dedup();
    for k in ks.into_iter().filter(|&k| k < cell.sheets) {
        let y = 1.0 + k as f32 * cell.gap;
        receivers.push(Receiver {
            point: at(on_line(y)),
            exact: Some(transmitted(per_sheet, alpha, (cell.sheets - 1 - k) as f32)),
            kind: Kind::InsideStack,
        });
    }
    let floor = on_line(0.0);
    if cell.sheets > 0 && (floor.x - o.x).abs() < half - 0.5 {
        receivers.push(Receiver {
            point: at(floor),
            exact: Some(transmitted(per_sheet, alpha, cell.sheets as f32)),
            kind: Kind::UnderStack,
        });
    }
    Ok(receivers)
}

/// What `layers` sheets of transmission t and coverage alpha let through (eq. 1, multiplied).
pub fn transmitted(t: Vec3, alpha: f32, layers: f32) -> Vec3 {
    let (t, alpha) = (t.clamp(Vec3::ZERO, Vec3::ONE), alpha.clamp(0.0, 1.0));
    (Vec3::ONE - (Vec3::ONE - t) * alpha).powf(layers)
}
