//! The sweep: one factor at a time around the base cell, each cell run and measured.

use std::path::Path;

use super::cell::Cell;
use super::{run_cell, Row};
use crate::gpu::GpuContext;
use crate::methods::METHODS;
use crate::scene;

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
    for method in METHODS {
        if quick && !method.quick {
            continue;
        }
        let algo = method.name;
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
