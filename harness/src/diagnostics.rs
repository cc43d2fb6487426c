//! `cssm plot`: the diagnostic plots of noise and filters (docs/accuracy.md), all drawn with
//! plot.rs:
//! 1. noise against filter: the standard deviation over seeds of filters of the CSSM2 map
//!    (single and bilinear taps, 5 to 49 of them) at receivers of uniform exact visibility,
//!    against the binomial prediction sqrt(p (1 - p) sum w^2) for independent texels;
//! 2. the 13-tap pattern with eq. 4's jitter range at several screen footprints;
//! 3. per-method error heat maps (with a colour bar) and a histogram of the errors;
//! 4. noise and error against the shadow-map resolution;
//! 5. the radially averaged power spectrum of the stochastic map's noise (flat: white).
//!
//! Plots 1 and 5 filter the read-back map on the CPU, written from the paper's formulas (the
//! GPU lookup itself is plot 3's and 4's subject).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use glam::{Vec2, Vec3};

use crate::accuracy;
use crate::gpu::{GpuContext, PassTimer};
use crate::gpu_scene::GpuScene;
use crate::methods::{self, cssm2::Cssm2, MethodOptions, ShadowMethod as _};
use crate::plot::{heat_map, histogram, save, Axis, Chart, Series, Style, PALETTE};
use crate::reference::{expected, Reference};
use crate::scene::Scene;

/// One filter of plot 1: (offset in texels, weight) of each tap; bilinear taps spread over 4.
struct Filter {
    name: &'static str,
    taps: Vec<Vec2>,
    bilinear: bool,
}

fn filters() -> Vec<Filter> {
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
fn footprint(filter: &Filter, p: Vec2) -> Vec<((i32, i32), f32)> {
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
fn uniform_partial_points(
    scene: &Scene,
    reference: &Reference,
    points: &accuracy::ShadingPoints,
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

fn cssm2_map(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    seed: u32,
) -> Result<(Cssm2, u32, Vec<[f32; 4]>)> {
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let method = Cssm2::new(ctx, gpu_scene, &options, false)?;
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
fn noise_against_filter(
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
fn tap_pattern(note: &str) -> Chart {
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

/// Radix-2 FFT in place (n a power of two), forward.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let a = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (c, s) = ((a * k as f64).cos(), (a * k as f64).sin());
                let (u, v) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[v] * c - im[v] * s, re[v] * s + im[v] * c);
                re[v] = re[u] - tr;
                im[v] = im[u] - ti;
                re[u] += tr;
                im[u] += ti;
            }
        }
        len <<= 1;
    }
}

/// Plot 5: the power spectrum of the difference of two seeds' maps (the noise, with the mean
/// structure removed), green channel "blocked" decisions, over the 256^2 window with the most
/// translucent texels, radially averaged.
fn spectrum(ctx: &GpuContext, scene: &Scene, gpu_scene: &GpuScene, note: &str) -> Result<Chart> {
    let (_, size, a) = cssm2_map(ctx, scene, gpu_scene, scene.seed)?;
    let (_, _, b) = cssm2_map(ctx, scene, gpu_scene, scene.seed + 1)?;
    let n = 256usize
        .min(size as usize)
        .next_power_of_two()
        .min(size as usize);
    if !n.is_power_of_two() || n < 32 {
        bail!("plot: the shadow map is too small for the spectrum");
    }
    // The decision at the nearest caster: green blocked there when the stored green depth is
    // that caster's depth (alpha holds the nearest caster's depth, shadow_pass docs).
    let blocked = |t: &[f32; 4]| (t[1] <= t[3] + 1e-6) as i32 as f64;
    let differs = |i: usize| blocked(&a[i]) != blocked(&b[i]);
    let (mut best, mut best_count) = ((0, 0), 0);
    let step = n / 2;
    for y0 in (0..=size as usize - n).step_by(step) {
        for x0 in (0..=size as usize - n).step_by(step) {
            let count = (y0..y0 + n)
                .step_by(4)
                .flat_map(|y| (x0..x0 + n).step_by(4).map(move |x| y * size as usize + x))
                .filter(|&i| differs(i))
                .count();
            if count > best_count {
                best = (x0, y0);
                best_count = count;
            }
        }
    }
    let mut re = vec![0.0f64; n * n];
    let mut im = vec![0.0f64; n * n];
    for y in 0..n {
        for x in 0..n {
            let i = (best.1 + y) * size as usize + best.0 + x;
            re[y * n + x] = blocked(&a[i]) - blocked(&b[i]);
        }
    }
    for y in 0..n {
        let (r, i) = (&mut re[y * n..(y + 1) * n], &mut im[y * n..(y + 1) * n]);
        fft(r, i);
    }
    for x in 0..n {
        let mut cr: Vec<f64> = (0..n).map(|y| re[y * n + x]).collect();
        let mut ci: Vec<f64> = (0..n).map(|y| im[y * n + x]).collect();
        fft(&mut cr, &mut ci);
        for y in 0..n {
            re[y * n + x] = cr[y];
            im[y * n + x] = ci[y];
        }
    }
    let bins = n / 2;
    let (mut power, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    for y in 0..n {
        for x in 0..n {
            let (fx, fy) = (x.min(n - x) as f64, y.min(n - y) as f64);
            let r = ((fx * fx + fy * fy).sqrt()) as usize;
            if r > 0 && r < bins {
                power[r] += re[y * n + x].powi(2) + im[y * n + x].powi(2);
                count[r] += 1;
            }
        }
    }
    let total: f64 = power.iter().sum::<f64>() / count.iter().sum::<usize>().max(1) as f64;
    let points: Vec<(f64, f64)> = (1..bins)
        .filter(|&r| count[r] > 0)
        .map(|r| (r as f64 / n as f64, power[r] / count[r] as f64 / total))
        .collect();
    Ok(Chart {
        title: "Power spectrum of the stochastic map's noise".into(),
        note: format!("{note}; two seeds' green decisions at the nearest caster differenced, {n}^2 texels at {:?}", best),
        x: Axis::linear("spatial frequency, cycles per texel"),
        y: Axis {
            range: Some((0.0, 2.0)),
            ..Axis::linear("power / mean power")
        },
        series: vec![
            Series::new("radially averaged power", PALETTE[0], Style::Line, points),
            Series::new("white noise", PALETTE[5], Style::Dashed, vec![(0.0, 1.0), (0.5, 1.0)]),
        ],
    })
}

/// Writes every plot for `scene` into `out`; returns the files.
pub fn plot_all(
    ctx: &GpuContext,
    scene: &Scene,
    out: &Path,
    algos: &[String],
    seeds: u32,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let note = format!("cssm plot {}, {}", scene.source.display(), ctx.info.name);
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let reference = Reference::new(scene);
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let any = methods::create("cssm2", ctx, &gpu_scene, &options)?;
    let buffers = accuracy::BufferPipelines::new(ctx, &gpu_scene, any.as_ref())?;
    let points = accuracy::shading_points(ctx, scene, &gpu_scene, &buffers)?;
    let exact = accuracy::reference_visibility(&reference, &points);

    let write = |chart: Chart, name: &str| -> Result<PathBuf> {
        let path = out.join(name);
        chart.write(&path)?;
        Ok(path)
    };
    let receivers = uniform_partial_points(scene, &reference, &points, 24);
    if receivers.is_empty() {
        eprintln!("cssm: plot: no receiver of uniform partial visibility in view: no noise plot");
    } else {
        written.push(write(
            noise_against_filter(ctx, scene, &gpu_scene, &receivers, seeds, &note)?,
            "noise_against_filter.png",
        )?);
    }
    written.push(write(tap_pattern(&note), "tap_pattern.png")?);
    written.push(write(
        spectrum(ctx, scene, &gpu_scene, &note)?,
        "noise_spectrum.png",
    )?);

    // Plot 3: heat maps and histograms of the error of one seed.
    let measured = points.measured();
    let mut hist = Vec::new();
    for (k, algo) in algos.iter().enumerate() {
        let method = methods::create(algo, ctx, &gpu_scene, &options)?;
        let pipelines = accuracy::BufferPipelines::new(ctx, &gpu_scene, method.as_ref())?;
        let (v, _) =
            accuracy::method_visibility(ctx, scene, &gpu_scene, method.as_ref(), &pipelines)?;
        let mut map = vec![f32::NAN; v.len()];
        let mut signed = Vec::new();
        for &i in &measured {
            let e = v[i] - exact[i];
            map[i] = e.abs().dot(Vec3::ONE) / 3.0;
            signed.push(e.dot(Vec3::ONE) / 3.0);
        }
        let pixmap = heat_map(
            &format!("|error| of {algo}, one seed"),
            &map,
            points.width,
            points.height,
            0.5,
        )?;
        let path = out.join(format!("error_{algo}.png"));
        save(&pixmap, &path)?;
        written.push(path);
        let mut s = Series::new(
            algo,
            PALETTE[k % PALETTE.len()],
            Style::Line,
            histogram(&signed, -0.6, 0.6, 48),
        );
        s.points.retain(|p| p.1 > 0.0 || p.0.abs() < 0.6);
        hist.push(s);
    }
    written.push(write(
        Chart {
            title: "Error histogram, one seed, lit shading points".into(),
            note: note.clone(),
            x: Axis::linear("visibility error (method - reference), mean of the channels"),
            y: Axis::log("fraction of pixels"),
            series: hist,
        },
        "error_histogram.png",
    )?);

    // Plot 4: error and noise against the map's resolution.
    let mut rmse_series = Vec::new();
    let mut noise_series = Vec::new();
    for (k, algo) in algos.iter().enumerate() {
        let (mut rmse, mut noise) = (Vec::new(), Vec::new());
        for size in [256u32, 512, 1024, 2048] {
            let mut s = scene.clone();
            s.shadow_map_size = size;
            let options = MethodOptions {
                shadow_map_size: size,
                ..Default::default()
            };
            let method = methods::create(algo, ctx, &gpu_scene, &options)?;
            let r = accuracy::evaluate(
                ctx,
                &s,
                &gpu_scene,
                method.as_ref(),
                &points,
                &exact,
                seeds.min(8),
            )?;
            rmse.push((size as f64, r.rmse));
            noise.push((size as f64, r.noise.max(1e-5)));
        }
        let c = PALETTE[k % PALETTE.len()];
        rmse_series.push(Series::new(
            &format!("{algo}: RMSE"),
            c,
            Style::LineAndPoints,
            rmse,
        ));
        noise_series.push(Series::new(
            &format!("{algo}: noise"),
            c,
            Style::Dashed,
            noise,
        ));
    }
    rmse_series.extend(noise_series);
    written.push(write(
        Chart {
            title: "Error and noise against shadow-map resolution".into(),
            note,
            x: Axis::log("texels per side"),
            y: Axis::log("RMSE (solid), noise: std over seeds (dashed)"),
            series: rmse_series,
        },
        "resolution.png",
    )?);
    Ok(written)
}
