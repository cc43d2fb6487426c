// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm1_lookup.wgsl: library. shadowedLightColor for CSSM1: one stochastic depth map per
// wavelength, each filtered by the 9-tap PCF, averaged into the RGB bands.
// Paper: McGuire & Enderton 2011, sec. 3.2 (CSSM1 shadowedLightColor: per wavelength,
//   I_lambda = L_lambda / n * sum_i (shadow[lambda](s_xy + Delta_i) > s_z)).
// requires: shadow_space.wgsl pcf9_lookup.wgsl
// conventions: see shadow_space.wgsl. Layer i of depth_maps is wavelength i. Wavelengths (the
//   kit's rule, not the paper's): the centres of count equal bins over 400-700 nm; bands: blue
//   below 500 nm, green 500-600, red from 600, so count >= 3 samples every band (3: 450, 550, 650
//   nm). An RGB material gives every wavelength its band's t (box rule), so CSSM1 then has
//   CSSM2's expectation for any count; RGB output is the mean visibility of each band.

const CSSM1_MAX_WAVELENGTHS: u32 = 16u;

fn cssm1_wavelength_nm(i: u32, count: u32) -> f32 {
    return 400.0 + 300.0 * (f32(i) + 0.5) / f32(count);
}

// 0 = red, 1 = green, 2 = blue: the RGB channel wavelength i belongs to.
fn cssm1_band(i: u32, count: u32) -> u32 {
    let nm = cssm1_wavelength_nm(i, count);
    if (nm < 500.0) {
        return 2u;
    }
    if (nm < 600.0) {
        return 1u;
    }
    return 0u;
}

fn cssm1_visibility(depth_maps: texture_depth_2d_array, compare_sampler: sampler_comparison, count: u32, s: vec3f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    var sum = vec3f(0.0);
    var samples = vec3f(0.0);
    let n = min(count, CSSM1_MAX_WAVELENGTHS);
    for (var i = 0u; i < n; i++) {
        let band = cssm1_band(i, n);
        let v = pcf9_visibility_layer(depth_maps, compare_sampler, i, s, depth_gradient, depth_bias);
        sum[band] += v;
        samples[band] += 1.0;
    }
    return sum / max(samples, vec3f(1.0));
}

fn cssm1_shadowed_light_color(depth_maps: texture_depth_2d_array, compare_sampler: sampler_comparison, count: u32, s: vec3f, depth_gradient: vec2f, light_color: vec3f, depth_bias: f32) -> vec3f {
    return light_color * cssm1_visibility(depth_maps, compare_sampler, count, s, depth_gradient, depth_bias);
}
