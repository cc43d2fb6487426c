// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_tinted.wgsl: binding module. The opaque depth map and transmittance colour map of
// Gosselin 04 and StarCraft II (Filion 09) at the receivers' shadow group (see
// visibility_cssm2.wgsl for the contract).
// Paper: McGuire & Enderton 2011, sec. 2 and 4 (Figure 4).
// requires: shadow_space.wgsl pcf9_lookup.wgsl tinted_lookup.wgsl
// provides:
//   fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f
// bindings:
//   @group(3) @binding(0) var tinted_depth_map: texture_depth_2d
//   @group(3) @binding(1) var tinted_compare_sampler: sampler_comparison   (Less, linear, clamp)
//   @group(3) @binding(2) var tinted_color_map: texture_2d<f32>            (Rgba8Unorm, filterable)
//   @group(3) @binding(3) var tinted_color_sampler: sampler                (linear, clamp)
// conventions: see visibility_cssm2.wgsl and tinted_lookup.wgsl.

@group(3) @binding(0) var tinted_depth_map: texture_depth_2d;
@group(3) @binding(1) var tinted_compare_sampler: sampler_comparison;
@group(3) @binding(2) var tinted_color_map: texture_2d<f32>;
@group(3) @binding(3) var tinted_color_sampler: sampler;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return tinted_visibility(tinted_depth_map, tinted_compare_sampler, tinted_color_map, tinted_color_sampler, s, depth_gradient, depth_bias);
}
