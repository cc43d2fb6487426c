//! The kit's random xi (wgsl/stochastic_hash.wgsl) on the GPU is bit-identical to an independent
//! CPU implementation of the documented hash (PCG3D of Jarzynski & Olano 2020, two rounds, seed
//! mixed in between), and is uniform on [0, 1): chi-square over 16 bins of 3 x 16,384 variates.
//! Being bit-identical, the CPU replica stands for the GPU in the independence tests below: the
//! three channels, neighbouring texels and consecutive seeds are uncorrelated. The stratified
//! xi (`cssm_xi_stratified`, CSSM2_XI = 2) too: bit-identical, uniform at a texel over seeds, and
//! stratified over neighbouring texels of one surface (a 13-texel mean spreads far less than
//! white noise's).

mod common;

use common::*;
use wgpu::util::DeviceExt as _;

fn pcg3d(mut v: [u32; 3]) -> [u32; 3] {
    for x in &mut v {
        *x = x.wrapping_mul(1664525).wrapping_add(1013904223);
    }
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[2]));
    v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
    v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
    for x in &mut v {
        *x ^= *x >> 16;
    }
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[2]));
    v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
    v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
    v
}

fn xi(p: [f32; 3], seed: u32) -> [f32; 3] {
    let h = pcg3d(p.map(f32::to_bits));
    let mixed = [
        h[0] ^ seed,
        h[1] ^ (seed ^ 0x9e37_79b9),
        h[2] ^ (seed ^ 0x7f4a_7c15),
    ];
    pcg3d(mixed).map(|x| (x >> 8) as f32 * (1.0 / 16_777_216.0))
}

/// The CPU replica of cssm_xi_stratified: R2 in 32-bit fixed point plus a per-surface rotation.
fn xi_stratified(texel: [u32; 2], key: [u32; 3], seed: u32) -> f32 {
    let dither = texel[0]
        .wrapping_mul(3_242_174_889)
        .wrapping_add(texel[1].wrapping_mul(2_447_445_414));
    let h = pcg3d(key);
    let rotation = pcg3d([h[0] ^ seed, h[1] ^ (seed ^ 0x9e37_79b9), h[2] ^ 0x2545_f491])[0];
    (dither.wrapping_add(rotation) >> 8) as f32 * (1.0 / 16_777_216.0)
}

const SHADER: &str = "// requires: stochastic_hash.wgsl\n\
@group(0) @binding(0) var<storage, read> positions: array<vec4f>;\n\
@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;\n\
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {\n\
    if (id.x >= arrayLength(&positions)) { return; }\n\
    let p = positions[id.x];\n\
    let texel = vec2u(id.x % 128u, id.x / 128u);\n\
    out[id.x] = vec4f(cssm_xi(p.xyz, bitcast<u32>(p.w)), cssm_xi_stratified(texel, vec3u(7u, 8u, 9u), bitcast<u32>(p.w)));\n\
}\n";

#[test]
fn xi_on_the_gpu_is_bit_identical_to_the_documented_hash_and_uniform() {
    let ctx = context();
    let n = 16_384usize;
    // Positions on a small grid (neighbouring fragments) and a few seeds, as the casters see them.
    let inputs: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let (x, z) = ((i % 128) as f32 * 0.01, (i / 128) as f32 * 0.01);
            [x - 0.5, 2.0, z - 0.5, f32::from_bits((i % 4) as u32 + 1)]
        })
        .collect();
    let composed = cssm::kit::compose_external("hash_bits.wgsl", SHADER, None).unwrap();
    let module = ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("hash_bits"),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
    let pipeline = ctx
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("hash_bits"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
    let input = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&inputs),
            usage: wgpu::BufferUsages::STORAGE,
        });
    let output = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (n * 16) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((n as u32).div_ceil(64), 1, 1);
    }
    ctx.queue.submit([encoder.finish()]);
    let bytes = ctx.read_buffer(&output, (n * 16) as u64).unwrap();
    let gpu: &[[f32; 4]] = bytemuck::cast_slice(&bytes);

    let mut bins = [0u32; 16];
    for (i, input) in inputs.iter().enumerate() {
        let want = xi([input[0], input[1], input[2]], input[3].to_bits());
        for c in 0..3 {
            assert_eq!(
                gpu[i][c].to_bits(),
                want[c].to_bits(),
                "variate {i} channel {c}: GPU {} vs CPU {}",
                gpu[i][c],
                want[c]
            );
            assert!((0.0..1.0).contains(&gpu[i][c]));
            bins[(gpu[i][c] * 16.0) as usize] += 1;
        }
        let texel = [(i % 128) as u32, (i / 128) as u32];
        let want = xi_stratified(texel, [7, 8, 9], input[3].to_bits());
        assert_eq!(
            gpu[i][3].to_bits(),
            want.to_bits(),
            "stratified variate {i}"
        );
    }
    // Chi-square with 15 degrees of freedom: 37.7 is its 0.999 quantile, so a uniform hash fails
    // this one time in a thousand (never, for these fixed inputs, once it has passed).
    let expected = (3 * n) as f64 / 16.0;
    let chi2: f64 = bins
        .iter()
        .map(|&b| (b as f64 - expected).powi(2) / expected)
        .sum();
    assert!(
        chi2 < 37.7,
        "xi is not uniform: chi-square {chi2} over bins {bins:?}"
    );
}

/// Pearson correlation of paired samples.
fn correlation(pairs: &[(f64, f64)]) -> f64 {
    let n = pairs.len() as f64;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// Positions one shadow-map texel apart on a caster (a 2048^2 map over 10 world units).
fn texel_grid(n: usize) -> Vec<[f32; 3]> {
    let step = 10.0 / 2048.0;
    (0..n)
        .map(|i| {
            let (x, z) = ((i % 256) as f32, (i / 256) as f32);
            [-3.0 + x * step, 1.25, -2.0 + z * step]
        })
        .collect()
}

// Under independence the sample correlation of n pairs is about normal with standard deviation
// 1 / sqrt(n); |r| < 4.5 / sqrt(n) fails a true null about once in 150,000.
fn assert_uncorrelated(pairs: &[(f64, f64)], what: &str) {
    let r = correlation(pairs);
    let bound = 4.5 / (pairs.len() as f64).sqrt();
    assert!(r.abs() < bound, "{what}: correlation {r} beyond {bound}");
}

#[test]
fn xi_channels_neighbouring_texels_and_consecutive_seeds_are_uncorrelated() {
    let n = 65_536;
    let grid = texel_grid(n);
    let xis: Vec<[f32; 3]> = grid.iter().map(|&p| xi(p, 7)).collect();
    // The three channels of one fragment: CSSM2 decides each colour channel with its own.
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let pairs: Vec<(f64, f64)> = xis.iter().map(|x| (x[a] as f64, x[b] as f64)).collect();
        assert_uncorrelated(&pairs, &format!("channels {a} and {b}"));
        // Joint uniformity: chi-square over 8 x 8 cells (63 dof; 0.999 quantile 103.4).
        let mut cells = [0u32; 64];
        for x in &xis {
            cells[(x[a] * 8.0) as usize * 8 + (x[b] * 8.0) as usize] += 1;
        }
        let e = n as f64 / 64.0;
        let chi2: f64 = cells.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        assert!(
            chi2 < 103.4,
            "channels {a}, {b} not jointly uniform: chi-square {chi2}"
        );
    }
    // Neighbouring texels along x and along z, and the same position in consecutive frames.
    for c in 0..3 {
        let along_x: Vec<(f64, f64)> = (0..n - 1)
            .filter(|i| i % 256 != 255)
            .map(|i| (xis[i][c] as f64, xis[i + 1][c] as f64))
            .collect();
        assert_uncorrelated(&along_x, &format!("channel {c}, neighbours along x"));
        let along_z: Vec<(f64, f64)> = (0..n - 256)
            .map(|i| (xis[i][c] as f64, xis[i + 256][c] as f64))
            .collect();
        assert_uncorrelated(&along_z, &format!("channel {c}, neighbours along z"));
        let next_seed: Vec<(f64, f64)> = grid
            .iter()
            .zip(&xis)
            .map(|(&p, x)| (x[c] as f64, xi(p, 8)[c] as f64))
            .collect();
        assert_uncorrelated(&next_seed, &format!("channel {c}, seeds 7 and 8"));
    }
    // Decisions, not only variates: at rho = 0.5 the blocked indicators of neighbours agree half
    // the time (binomial, n = 65,280: 4.5 standard deviations is 0.0088).
    let pairs: Vec<(bool, bool)> = (0..n - 1)
        .filter(|i| i % 256 != 255)
        .map(|i| (xis[i][1] < 0.5, xis[i + 1][1] < 0.5))
        .collect();
    let agree = pairs.iter().filter(|(a, b)| a == b).count() as f64 / pairs.len() as f64;
    let bound = 4.5 * (0.25 / pairs.len() as f64).sqrt();
    assert!(
        (agree - 0.5).abs() < bound,
        "neighbouring decisions agree {agree} of the time"
    );
}

/// The stratified xi: uniform at one texel over seeds (what makes CSSM2's decision unbiased),
/// independent between surface keys, and spread evenly over neighbouring texels: the mean over
/// CSSM2's 13-tap neighbourhood varies much less than 13 independent variates' 1 / (12 x 13).
#[test]
fn the_stratified_xi_is_uniform_per_texel_and_stratified_over_texels() {
    let mut bins = [0u32; 16];
    let seeds = 16_384u32;
    for seed in 0..seeds {
        bins[(xi_stratified([37, 91], [1, 2, 3], seed) * 16.0) as usize] += 1;
    }
    let expected = seeds as f64 / 16.0;
    let chi2: f64 = bins
        .iter()
        .map(|&b| (b as f64 - expected).powi(2) / expected)
        .sum();
    assert!(chi2 < 37.7, "not uniform over seeds: {chi2} {bins:?}");
    // Two surfaces at the same texel: uncorrelated over seeds.
    let pairs: Vec<(f64, f64)> = (0..4096)
        .map(|seed| {
            (
                xi_stratified([5, 5], [1, 2, 3], seed) as f64,
                xi_stratified([5, 5], [1, 2, 4], seed) as f64,
            )
        })
        .collect();
    assert_uncorrelated(&pairs, "two surfaces at one texel");
    // A cross of 13 texels (radius 2, as CSSM2's taps reach), at many places and seeds.
    let offsets: Vec<(i32, i32)> = (-2i32..=2)
        .flat_map(|y| (-2i32..=2).map(move |x| (x, y)))
        .filter(|(x, y)| x.abs() + y.abs() <= 2)
        .collect();
    assert_eq!(offsets.len(), 13);
    let means: Vec<f64> = (0..2048u32)
        .map(|k| {
            let (cx, cy) = (10 + (k * 7) % 500, 10 + (k * 13) % 500);
            offsets
                .iter()
                .map(|&(x, y)| {
                    xi_stratified(
                        [(cx as i32 + x) as u32, (cy as i32 + y) as u32],
                        [9, 9, 9],
                        k,
                    ) as f64
                })
                .sum::<f64>()
                / 13.0
        })
        .collect();
    let mean = means.iter().sum::<f64>() / means.len() as f64;
    let variance = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / means.len() as f64;
    // Measured 0.27 of white noise's; half of it is far outside white noise's sampling error
    // here (about 3% of its variance for 2048 means).
    let white = 1.0 / (12.0 * 13.0);
    assert!(
        variance < white / 2.0,
        "a 13-texel mean spreads {variance}, white noise {white}"
    );
    eprintln!("13-texel mean variance: stratified {variance:.6}, white {white:.6}");
}
