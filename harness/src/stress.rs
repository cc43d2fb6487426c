//! `cssm stress`: the numerical-stability sweep behind docs/stability.md. Each cell is a small
//! generated scene (an opaque floor and box, a stack of translucent sheets) written to disk and
//! loaded like any other, so the sweep runs the real readers and passes. Per cell, at receivers
//! whose exact visibility is known (the CPU reference for the floor and the box; the closed-form
//! product of the sheets above for receivers on and under the stack):
//! - acne: the largest 1 - mean visibility at directly lit receivers (exact 1);
//! - leak: the largest mean visibility at receivers behind the opaque box (exact 0), under it at
//!   contact and in its shadow;
//! - stack error: the largest |mean - exact| at receivers on sheet k of the stack (which see
//!   exactly the sheets above) and under it, in standard errors of the mean (with the binomial
//!   floor of 13 taps);
//! - any NaN or infinity in the lookup's output.
//!
//! The sweep is one factor at a time around a base cell (CSSM2, Rgba16Float, 2048^2, light 60
//! degrees above the floor, 16 sheets 0.01 apart, the scene at the origin, extent 20).

use std::path::Path;

use anyhow::{Context as _, Result};
use glam::Vec3;

use crate::generate::{write_file, ObjBuilder};
use crate::gpu::GpuContext;
use crate::gpu_scene::GpuScene;
use crate::methods::{self, MethodOptions};
use crate::probe::{self, ProbeOptions, ProbePoint};
use crate::reference::Reference;
use crate::scene;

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

/// One row of the sweep.
#[derive(Debug, serde::Serialize)]
pub struct Row {
    pub sweep: String,
    pub value: String,
    pub algo: String,
    pub format: String,
    pub acne: f64,
    pub leak: f64,
    /// |mean - exact| in standard errors at receivers on the sheets (each sees the sheets above
    /// it) and on the floor under the stack; None where the method is not unbiased for coloured
    /// stacks.
    pub inside_stack_se: Option<f64>,
    pub under_stack_se: Option<f64>,
    pub non_finite: usize,
    /// The constant depth bias as a distance along the light (world units, through
    /// `Scene::light_depth_per_world`): the least spacing of sheets a receiver inside a stack
    /// can resolve.
    pub bias_world: f64,
    pub safe: bool,
    /// Why the cell could not run (an error is a result here: the envelope's edge).
    pub error: Option<String>,
}

/// Acne and leak within this, and the stack within 5 standard errors: "safe".
pub const ACNE_LEAK_LIMIT: f64 = 0.02;
pub const STACK_LIMIT_SE: f64 = 5.0;
const SEEDS: u32 = 16;

/// Methods that are unbiased for the coloured stack (the others are checked for acne and leaks).
fn unbiased(algo: &str) -> bool {
    matches!(algo, "cssm2" | "cssm2-msaa" | "cssm1")
}

struct Receiver {
    point: ProbePoint,
    /// Exact visibility, or None: take the reference's.
    exact: Option<Vec3>,
    kind: Kind,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Lit,
    Blocked,
    InsideStack,
    UnderStack,
}

fn light_direction(cell: &Cell) -> Vec3 {
    let e = cell.elevation_deg.to_radians();
    Vec3::new(e.cos(), -e.sin(), 0.0).normalize()
}

/// Writes the cell's scene into `dir` and returns its receivers.
fn write_scene(cell: &Cell, dir: &Path) -> Result<Vec<Receiver>> {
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
fn transmitted(t: Vec3, alpha: f32, layers: f32) -> Vec3 {
    let (t, alpha) = (t.clamp(Vec3::ZERO, Vec3::ONE), alpha.clamp(0.0, 1.0));
    (Vec3::ONE - (Vec3::ONE - t) * alpha).powf(layers)
}

/// Runs one cell in `dir` (a scratch folder).
pub fn run_cell(ctx: &GpuContext, cell: &Cell, dir: &Path, sweep: &str, value: &str) -> Row {
    let mut row = Row {
        sweep: sweep.into(),
        value: value.into(),
        algo: cell.algo.into(),
        format: format!("{:?}", cell.format),
        acne: 0.0,
        leak: 0.0,
        inside_stack_se: None,
        under_stack_se: None,
        non_finite: 0,
        bias_world: 0.0,
        safe: false,
        error: None,
    };
    match measure(ctx, cell, dir, &mut row) {
        Ok(()) => {
            row.safe = row.non_finite == 0
                && row.acne <= ACNE_LEAK_LIMIT
                && row.leak <= ACNE_LEAK_LIMIT
                && row.inside_stack_se.is_none_or(|z| z <= STACK_LIMIT_SE)
                && row.under_stack_se.is_none_or(|z| z <= STACK_LIMIT_SE);
        }
        Err(e) => row.error = Some(format!("{e:#}")),
    }
    row
}

fn measure(ctx: &GpuContext, cell: &Cell, dir: &Path, row: &mut Row) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let receivers = write_scene(cell, dir)?;
    let scene = scene::config::load(&dir.join("stress.toml"))?;
    let gpu_scene = GpuScene::upload(ctx, &scene)?;
    let options = MethodOptions {
        shadow_map_size: cell.map,
        color_format: cell.format,
        ..Default::default()
    };
    let method = methods::create(cell.algo, ctx, &gpu_scene, &options)?;
    row.bias_world = bias_along_light(&scene, method.as_ref());
    let points: Vec<ProbePoint> = receivers.iter().map(|r| r.point).collect();
    let result = probe::probe(
        ctx,
        &scene,
        &gpu_scene,
        method.as_ref(),
        &points,
        &ProbeOptions {
            seeds: SEEDS,
            ..Default::default()
        },
    )?;
    let reference = Reference::new(&scene);
    let (mut inside, mut under): (Option<f64>, Option<f64>) = (None, None);
    for (i, r) in receivers.iter().enumerate() {
        let mean = result.mean[i];
        if !mean.is_finite() || !result.std_dev[i].is_finite() {
            row.non_finite += 1;
            continue;
        }
        let exact = r
            .exact
            .unwrap_or_else(|| reference.visibility(r.point.position));
        match r.kind {
            Kind::Lit if exact.min_element() > 0.999 => {
                row.acne = row.acne.max((1.0 - mean.min_element()) as f64);
            }
            Kind::Blocked if exact.max_element() < 0.001 => {
                row.leak = row.leak.max(mean.max_element() as f64);
            }
            Kind::InsideStack | Kind::UnderStack if unbiased(cell.algo) => {
                let se = result.std_error(i);
                let slot = if r.kind == Kind::InsideStack {
                    &mut inside
                } else {
                    &mut under
                };
                for c in 0..3 {
                    let p = exact[c].clamp(0.0, 1.0) as f64;
                    let floor = (p * (1.0 - p) / (13.0 * SEEDS as f64)).sqrt();
                    let z =
                        ((mean[c] - exact[c]).abs() as f64) / (se[c] as f64).max(floor).max(1e-4);
                    *slot = Some(slot.unwrap_or(0.0).max(z));
                }
            }
            _ => {}
        }
    }
    row.inside_stack_se = inside;
    row.under_stack_se = under;
    Ok(())
}

/// The method's constant bias in world units along the light.
fn bias_along_light(scene: &scene::Scene, method: &dyn methods::ShadowMethod) -> f64 {
    let per_world = scene.light_depth_per_world() as f64;
    scene.depth_bias(methods::default_depth_bias(method)) as f64 / per_world.max(1e-30)
}

/// The whole sweep, with `progress` called before each cell (index, count, label).
pub fn sweep(
    ctx: &GpuContext,
    scratch: &Path,
    quick: bool,
    mut progress: impl FnMut(usize, usize, &str),
) -> Vec<Row> {
    let base = Cell::default();
    let mut cells: Vec<(String, String, Cell)> = Vec::new();
    let mut add = |sweep: &str, value: String, cell: Cell| cells.push((sweep.into(), value, cell));
    let formats = [
        wgpu::TextureFormat::Rgba16Float,
        wgpu::TextureFormat::Rgb10a2Unorm,
        wgpu::TextureFormat::Rgba32Float,
    ];
    let angles: &[f32] = if quick {
        &[5.0, 45.0, 89.5]
    } else {
        &[0.5, 2.0, 5.0, 15.0, 30.0, 45.0, 60.0, 80.0, 89.5]
    };
    for &a in angles {
        add(
            "light elevation (deg)",
            format!("{a}"),
            Cell {
                elevation_deg: a,
                ..base.clone()
            },
        );
    }
    for f in formats {
        for (sheets, gap) in [
            (1, 0.01),
            (16, 0.01),
            (256, 0.001),
            (1024, 0.0005),
            (16, 1e-4),
        ] {
            if quick && sheets > 256 {
                continue;
            }
            add(
                "sheets x gap",
                format!("{sheets} x {gap}"),
                Cell {
                    format: f,
                    sheets,
                    gap,
                    ..base.clone()
                },
            );
        }
    }
    // Half-transparent sheets: a sheet the bias hides doubles a receiver's light, so this finds
    // the least spacing each format and method resolves inside a stack.
    let gaps: &[f32] = if quick {
        &[0.01, 0.001]
    } else {
        &[0.03, 0.01, 0.003, 0.001, 1e-4]
    };
    for (algo, f) in [
        ("cssm2", wgpu::TextureFormat::Rgba16Float),
        ("cssm2", wgpu::TextureFormat::Rgb10a2Unorm),
        ("cssm2", wgpu::TextureFormat::Rgba32Float),
        ("cssm1", wgpu::TextureFormat::Rgba16Float),
    ] {
        for &gap in gaps {
            if quick && algo == "cssm1" {
                continue;
            }
            add(
                "8 sheets, t = 0.5, gap",
                format!("{gap}"),
                Cell {
                    algo,
                    format: f,
                    sheets: 8,
                    gap,
                    sheet_material: Some((0.5, 1.0)),
                    ..base.clone()
                },
            );
        }
    }
    let algos: &[&'static str] = &[
        "cssm2",
        "cssm2-msaa",
        "cssm1",
        "end10",
        "wil78",
        "gos04",
        "fil09",
    ];
    for &algo in algos {
        if quick && !matches!(algo, "cssm2" | "cssm1" | "wil78") {
            continue;
        }
        add(
            "method",
            algo.to_string(),
            Cell {
                algo,
                ..base.clone()
            },
        );
    }
    let extents: &[f32] = if quick {
        &[10.0, 1000.0]
    } else {
        &[10.0, 100.0, 1000.0, 10000.0, 100000.0]
    };
    for &e in extents {
        add(
            "depth range (extent : feature)",
            format!("1:{e}"),
            Cell {
                extent: e,
                ..base.clone()
            },
        );
    }
    let offsets: &[f32] = if quick {
        &[0.0, 1e5]
    } else {
        &[0.0, 1e3, 1e5, 1e6, 1e7]
    };
    for &o in offsets {
        add(
            "distance from the origin",
            format!("{o:e}"),
            Cell {
                offset: o,
                ..base.clone()
            },
        );
    }
    // The device's limit, or the harness's (which refuses larger maps) where that is lower.
    let max = ctx
        .device
        .limits()
        .max_texture_dimension_2d
        .min(scene::MAX_TEXTURE_SIDE);
    let maps: Vec<u32> = if quick {
        vec![64, 2048]
    } else {
        vec![64, 256, 1024, 4096, max]
    };
    for m in maps {
        add(
            "shadow map side",
            format!("{m}"),
            Cell {
                map: m,
                ..base.clone()
            },
        );
    }
    add(
        "spot light",
        "cone 100 deg".into(),
        Cell {
            spot: true,
            ..base.clone()
        },
    );
    for b in [1.0 / 2048.0, 1.0 / 8192.0, 0.0] {
        add(
            "constant depth bias",
            format!("{b:e}"),
            Cell {
                depth_bias: Some(b),
                ..base.clone()
            },
        );
    }
    let extremes: &[(f32, f32)] = &[
        (0.0, 1.0),
        (1.0, 1.0),
        (1e-7, 1.0),
        (1.0 - 1e-7, 1.0),
        (1e-40, 1.0),
        (0.5, 0.0),
        (0.5, 1e-7),
        (0.5, 1.0 - 1e-7),
        (0.5, 1e-40),
    ];
    for &(t, alpha) in extremes {
        if quick && !(t == 1e-40 || alpha == 1e-40 || t == 0.0) {
            continue;
        }
        add(
            "sheet t, alpha",
            format!("{t:e}, {alpha:e}"),
            Cell {
                sheets: 4,
                sheet_material: Some((t, alpha)),
                ..base.clone()
            },
        );
    }
    let n = cells.len();
    cells
        .into_iter()
        .enumerate()
        .map(|(i, (sweep, value, cell))| {
            progress(i, n, &format!("{sweep} = {value}, {}", cell.algo));
            run_cell(
                ctx,
                &cell,
                &scratch.join(format!("cell{i}")),
                &sweep,
                &value,
            )
        })
        .collect()
}

fn se(z: Option<f64>) -> String {
    z.map(|z| format!("{z:.1}")).unwrap_or_else(|| "-".into())
}

/// The rows as the markdown table of docs/stability.md.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::from(
        "| sweep | value | method | format | acne | leak | inside the stack (SE) | under the stack (SE) | NaN/inf | bias (world) | safe |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let format = match r.algo.as_str() {
            "cssm2" => r.format.clone(),
            _ => "-".into(),
        };
        if let Some(e) = &r.error {
            out.push_str(&format!(
                "| {} | {} | {} | {format} | - | - | - | - | - | - | no: {} |\n",
                r.sweep,
                r.value,
                r.algo,
                e.lines().next().unwrap_or("").replace('|', "/")
            ));
            continue;
        }
        out.push_str(&format!(
            "| {} | {} | {} | {format} | {:.4} | {:.4} | {} | {} | {} | {:.1e} | {} |\n",
            r.sweep,
            r.value,
            r.algo,
            r.acne,
            r.leak,
            se(r.inside_stack_se),
            se(r.under_stack_se),
            r.non_finite,
            r.bias_world,
            if r.safe { "yes" } else { "**no**" }
        ));
    }
    out
}
