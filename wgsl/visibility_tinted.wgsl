// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_tinted.wgsl: bindings. The opaque depth map and transmittance colour map of
// Gosselin 04 and StarCraft II (Filion 09) at the receivers' shadow group (the contract:
// visibility_cssm2.wgsl).
// Paper: McGuire & Enderton 2011, sec. 2 and 4 (Figure 4).
// requires: shadow_space.wgsl pcf9_lookup.wgsl tinted_lookup.wgsl
// conventions: see visibility_cssm2.wgsl and tinted_lookup.wgsl. tinted_compare_sampler: compare
//   Less, linear, clamp; tinted_color_map: Rgba8Unorm, filtered by tinted_color_sampler (linear,
//   clamp).

@group(3) @binding(0) var tinted_depth_map: texture_depth_2d;
@group(3) @binding(1) var tinted_compare_sampler: sampler_comparison;
@group(3) @binding(2) var tinted_color_map: texture_2d<f32>;
@group(3) @binding(3) var tinted_color_sampler: sampler;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return tinted_visibility(tinted_depth_map, tinted_compare_sampler, tinted_color_map, tinted_color_sampler, s, depth_gradient, depth_bias);
}
