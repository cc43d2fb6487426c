//! Plots 1 and 2: noise against the filter (the binomial prediction beside it), the 13-tap
//! pattern with its jitter.

use anyhow::Result;
use glam::{Vec2, Vec3};

use crate::gpu::scene::GpuScene;
use crate::gpu::{GpuContext, PassTimer};
use crate::methods::{self, cssm2::Cssm2, MethodOptions, ShadowMethod as _};
use crate::plot::{Axis, Chart, Series, Style, PALETTE};
use crate::receivers::shading_points::ShadingPoints;
use crate::reference::{expected, Reference};
use crate::scene::Scene;

/// One filter of plot 1: (offset in texels, weight) of each tap; bilinear taps spread over 4.
pub(super) struct Filter {
    name: &'static str,
    taps: Vec<Vec2>,
    bilinear: bool,
}

pub(super) fn filters() -> Vec<Filter> {
    let grid = |n: i32, spacing: f32| -> Vec<Vec2> {
        let h = (n - 1) / 2;
        (-h..=h)
            .flat_map(|j| (-h..=h).map(move |i| Vec2::new(i as f32, j as f32) * spacing))
            .collect()
    };
    let cssm2: Vec<Vec2> = expected::CSSM2_TAPS
        .iter()
        .map(|&(x, y)| Vec2::new(x, y))
        .collect();
    let d = std::f32::consts::FRAC_1_SQRT_2 * 2.0;
    let pcf9 = vec![
        Vec2::ZERO,
        Vec2::new(2.0, 0.0),
        Vec2::new(d, d),
        Vec2::new(0.0, 2.0),
        Vec2::new(-d, d),
        Vec2::new(-2.0, 0.0),
        Vec2::new(-d, -d),
        Vec2::new(0.0, -2.0),
        Vec2::new(d, -d),
    ];
    vec![
        Filter {
            name: "5 taps, cross",
            taps: vec![
                Vec2::ZERO,
                Vec2::new(4.0, 0.0),
                Vec2::new(-4.0, 0.0),
                Vec2::new(0.0, 4.0),
                Vec2::new(0.0, -4.0),
            ],
            bilinear: false,
        },
        Filter {
            name: "9 bilinear (baselines' PCF)",
            taps: pcf9,
            bilinear: true,
        },
        Filter {
            name: "13 taps (eq. 3)",
            taps: cssm2.clone(),
            bilinear: false,
        },
        Filter {
            name: "13 bilinear",
            taps: cssm2,
            bilinear: true,
        },
        Filter {
            name: "25 taps, 5 x 5",
            taps: grid(5, 3.0),
            bilinear: false,
        },
        Filter {
            name: "49 taps, 7 x 7",
            taps: grid(7, 2.0),
            bilinear: false,
        },
    ]
}

/// The (texel, weight) pairs a filter reads around texel position p.
pub(super) fn footprint(filter: &Filter, p: Vec2) -> Vec<((i32, i32), f32)> {
    let n = filter.taps.len() as f32;
    let mut out: Vec<((i32, i32), f32)> = Vec::new();
    let mut add = |t: (i32, i32), w: f32| match out.iter_mut().find(|(k, _)| *k == t) {
        Some((_, acc)) => *acc += w,
        None => out.push((t, w)),
    };
    for &o in &filter.taps {
        let q = p + o;
        if filter.bilinear {
            let b = q - Vec2::splat(0.5);
            let (f, base) = (b.fract(), b.floor());
            let (i, j) = (base.x as i32, base.y as i32);
            add((i, j), (1.0 - f.x) * (1.0 - f.y) / n);
            add((i + 1, j), f.x * (1.0 - f.y) / n);
            add((i, j + 1), (1.0 - f.x) * f.y / n);
            add((i + 1, j + 1), f.x * f.y / n);
        } else {
            add((q.x.floor() as i32, q.y.floor() as i32), 1.0 / n);
        }
    }
    out
}

/// Receivers for plots 1 and 5: camera shading points whose exact visibility (green) is partial
/// and the same over 12 texels around them.
pub(super) fn uniform_partial_points(
    scene: &Scene,
    reference: &Reference,
    points: &ShadingPoints,
    max: usize,
) -> Vec<(Vec3, f32)> {
    let measured = points.measured();
    let step = (measured.len() / (max * 40)).max(1);
    let mut out = Vec::new();
    for &i in measured.iter().step_by(step) {
        let p = points.positions[i].unwrap();
        let v = reference.visibility(p).y;
        if !(0.1..=0.9).contains(&v) {
            continue;
        }
        let reach = 12.0 * scene.texel_world_size(p);
        let uniform = (0..12).all(|k| {
            let a = k as f32 * std::f32::consts::TAU / 12.0;
            let q = p + Vec3::new(a.cos() * reach, 0.0, a.sin() * reach);
            (reference.visibility(q).y - v).abs() < 1e-3
        });
        if uniform {
            out.push((p, v));
            if out.len() == max {
                break;
            }
        }
    }
    out
}

pub(super) fn cssm2_map(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    seed: u32,
) -> Result<(Cssm2, u32, Vec<[f32; 4]>)> {
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let method = Cssm2::new(ctx, gpu_scene, &options, &crate::methods::cssm2::FULL)?;
    method.generate(
        ctx,
        gpu_scene,
        &scene.shadow_light(),
        seed,
        &mut PassTimer::disabled(),
    )?;
    let (size, texels) = method.read_texels(ctx)?;
    Ok((method, size, texels))
}

/// Plot 1.
pub(super) fn noise_against_filter(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    receivers: &[(Vec3, f32)],
    seeds: u32,
    note: &str,
) -> Result<Chart> {
    let light = scene.light_from_world();
    let filters = filters();
    let bias = scene.depth_bias(methods::cssm2::default_depth_bias_for(
        MethodOptions::default().color_format,
    ));
    // Per filter and receiver: the estimates over seeds.
    let mut estimates = vec![vec![Vec::new(); receivers.len()]; filters.len()];
    for k in 0..seeds {
        let (_, size, texels) = cssm2_map(ctx, scene, gpu_scene, scene.seed + k)?;
        for (r, (p, _)) in receivers.iter().enumerate() {
            let clip = light * p.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let s = Vec2::new(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y) * size as f32;
            let delta = expected::jitter(s, 1.0);
            for (f, filter) in filters.iter().enumerate() {
                let mut lit = 0.0;
                for ((i, j), w) in footprint(filter, s + delta) {
                    let (i, j) = (i.clamp(0, size as i32 - 1), j.clamp(0, size as i32 - 1));
                    let stored = texels[(j as u32 * size + i as u32) as usize][1];
                    if stored > ndc.z - bias {
                        lit += w;
                    }
                }
                estimates[f][r].push(lit as f64);
            }
        }
    }
    let std = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1).max(1) as f64).sqrt()
    };
    let mut measured = Vec::new();
    let mut predicted = Vec::new();
    for (f, filter) in filters.iter().enumerate() {
        let (mut s_sum, mut p_sum, mut n_eff) = (0.0, 0.0, 0.0);
        for (r, (_, p)) in receivers.iter().enumerate() {
            s_sum += std(&estimates[f][r]);
            let w2: f32 = footprint(filter, Vec2::new(100.3, 100.6))
                .iter()
                .map(|(_, w)| w * w)
                .sum();
            p_sum += ((p * (1.0 - p)) as f64 * w2 as f64).sqrt();
            n_eff += 1.0 / w2 as f64;
        }
        let n = receivers.len() as f64;
        measured.push((n_eff / n, s_sum / n, filter.name));
        predicted.push((n_eff / n, p_sum / n));
    }
    measured.sort_by(|a, b| a.0.total_cmp(&b.0));
    predicted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut dots = Series::new(
        "measured (std over seeds, green channel)",
        PALETTE[0],
        Style::Points,
        measured.iter().map(|m| (m.0, m.1)).collect(),
    );
    dots.point_labels = measured.iter().map(|m| m.2.to_string()).collect();
    Ok(Chart {
        title: "Noise against filter: CSSM2 map, receivers of uniform partial visibility".into(),
        note: format!("{note}; {} receivers, {seeds} seeds", receivers.len()),
        x: Axis::log("independent texels read, 1 / sum of squared weights"),
        y: Axis::log("standard deviation of one lookup"),
        series: vec![
            dots,
            Series::new(
                "binomial prediction sqrt(p (1 - p) sum w^2)",
                PALETTE[5],
                Style::Dashed,
                predicted,
            ),
        ],
    })
}

/// Plot 2.
pub(super) fn tap_pattern(note: &str) -> Chart {
    let taps: Vec<(f64, f64)> = expected::CSSM2_TAPS
        .iter()
        .map(|&(x, y)| (x as f64, y as f64))
        .collect();
    let mut series = Vec::new();
    for (k, footprint) in [0.125f32, 0.5, 1.0, 2.0].into_iter().enumerate() {
        // Eq. 4's range: |delta| <= 1 / (6 max(footprint, 1/12)) per axis.
        let r = (1.0 / (6.0 * footprint.max(1.0 / 12.0))) as f64;
        let mut points = Vec::new();
        for &(x, y) in &taps {
            for (dx, dy) in [(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r)] {
                points.push((x + dx, y + dy));
            }
            points.push((f64::NAN, f64::NAN));
        }
        series.push(Series::new(
            &format!("jitter range, {footprint} texels per pixel"),
            PALETTE[k],
            Style::Line,
            points,
        ));
    }
    series.push(Series::new(
        "the 13 taps of eq. 3",
        PALETTE[7],
        Style::Points,
        taps,
    ));
    Chart {
        title: "The 13-tap pattern and eq. 4's jitter".into(),
        note: note.into(),
        // The plot area is 780 x 420 pixels: equal scales on both axes.
        x: Axis {
            range: Some((-17.6, 17.6)),
            ..Axis::linear("texels")
        },
        y: Axis {
            range: Some((-9.5, 9.5)),
            ..Axis::linear("texels")
        },
        series,
    }
}
