// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_cssm2.wgsl: bindings. CSSM2's shadow map at the receivers' shadow group and the one
// visibility function every receiver calls.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4 (shadowedLightColor = L * visibility).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: every visibility_*.wgsl binds at @group(3) (edit the number in one line to fit an
//   engine's layout) and defines fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f,
//   depth_gradient: vec2f, depth_bias: f32) -> vec3f, so a receiver (lit surfaces, particles, fog,
//   probes) is written once and composed with any method: concatenate the visibility module
//   first. Arguments as cssm2_lookup.wgsl; explicit derivatives, so valid in any control flow and
//   stage. cssm2_shadow_map: the CSSM2 colour target, bound as unfilterable-float.

@group(3) @binding(0) var cssm2_shadow_map: texture_2d<f32>;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return cssm2_visibility_grad(cssm2_shadow_map, s, ds_dx, ds_dy, depth_gradient, depth_bias);
}
