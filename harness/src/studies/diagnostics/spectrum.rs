//! Plot 5: the radially averaged power spectrum of the stochastic map's noise.

use anyhow::{bail, Result};

use super::noise::cssm2_map;
use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::plot::{Axis, Chart, Series, Style, PALETTE};
use crate::scene::Scene;

/// Radix-2 FFT in place (n a power of two), forward.
pub(super) fn fft(re: &mut [f64], im: &mut [f64]) {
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
pub(super) fn spectrum(
    ctx: &GpuContext,
    scene: &Scene,
    gpu_scene: &GpuScene,
    note: &str,
) -> Result<Chart> {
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
