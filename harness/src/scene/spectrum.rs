//! The kit's wavelength sampling (mirrors wgsl/cssm1_lookup.wgsl): `count` samples at the centres
//! of equal bins over 400-700 nm; bands blue < 500 nm <= green < 600 nm <= red.

/// Shortest and longest wavelength covered, in nm.
pub const RANGE_NM: (f32, f32) = (400.0, 700.0);

pub fn wavelength_nm(i: u32, count: u32) -> f32 {
    RANGE_NM.0 + (RANGE_NM.1 - RANGE_NM.0) * (i as f32 + 0.5) / count as f32
}

/// RGB channel index (0 red, 1 green, 2 blue) of a wavelength.
pub fn band(nm: f32) -> usize {
    if nm < 500.0 {
        2
    } else if nm < 600.0 {
        1
    } else {
        0
    }
}

/// Linear interpolation of bin-centred `samples` at `nm`, clamped to the first and last sample.
pub fn sample(samples: &[f32], nm: f32) -> f32 {
    let k = samples.len();
    if k == 1 {
        return samples[0];
    }
    // Position in sample units: sample j sits at wavelength_nm(j, k).
    let x =
        ((nm - RANGE_NM.0) / (RANGE_NM.1 - RANGE_NM.0) * k as f32 - 0.5).clamp(0.0, (k - 1) as f32);
    let j = (x.floor() as usize).min(k - 2);
    let f = x - j as f32;
    samples[j] * (1.0 - f) + samples[j + 1] * f
}

/// RGB band means of bin-centred spectral samples (what RGB methods see of a spectral material).
pub fn band_means(samples: &[f32]) -> [f32; 3] {
    let mut sum = [0.0f32; 3];
    let mut n = [0.0f32; 3];
    let k = samples.len() as u32;
    for (j, &v) in samples.iter().enumerate() {
        let b = band(wavelength_nm(j as u32, k));
        sum[b] += v;
        n[b] += 1.0;
    }
    // A band with no sample (K < 3) takes the interpolated value at its centre.
    let centre = [650.0, 550.0, 450.0];
    [0, 1, 2].map(|b| {
        if n[b] > 0.0 {
            sum[b] / n[b]
        } else {
            sample(samples, centre[b])
        }
    })
}
