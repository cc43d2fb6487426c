// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_cssm1.wgsl: bindings. CSSM1's per-wavelength depth maps at the receivers' shadow
// group and its shadow_visibility (the contract: visibility_cssm2.wgsl).
// Paper: McGuire & Enderton 2011, sec. 3.2 (CSSM1 shadowedLightColor).
// requires: shadow_space.wgsl pcf9_lookup.wgsl cssm1_lookup.wgsl
// conventions: see visibility_cssm2.wgsl and cssm1_lookup.wgsl. cssm1_depth_maps: one layer per
//   wavelength; cssm1_compare_sampler: compare Less, linear, clamp; bind cssm1_params as 16
//   bytes. The PCF taps ignore the derivatives (hardware bilinear comparison at level 0).

struct Cssm1Params {
    // Layers in cssm1_depth_maps, 3 to CSSM1_MAX_WAVELENGTHS.
    wavelengths: u32,
}

@group(3) @binding(0) var cssm1_depth_maps: texture_depth_2d_array;
@group(3) @binding(1) var cssm1_compare_sampler: sampler_comparison;
@group(3) @binding(2) var<uniform> cssm1_params: Cssm1Params;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return cssm1_visibility(cssm1_depth_maps, cssm1_compare_sampler, cssm1_params.wavelengths, s, depth_gradient, depth_bias);
}
