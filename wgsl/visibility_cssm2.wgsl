// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_cssm2.wgsl: binding module. CSSM2's shadow resources at the receivers' shadow group
// and the one visibility function every receiver calls.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4 (shadowedLightColor = L * visibility).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// provides:
//   fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f
// bindings:
//   @group(3) @binding(0) var cssm2_shadow_map: texture_2d<f32>   (unfilterable-float: the CSSM2
//                          colour target, Rgba16Float, Rgb10a2Unorm or Rgba32Float)
// conventions: every visibility_*.wgsl module binds at @group(3) and provides shadow_visibility
//   with this signature, so a receiver (lit surfaces, particles, fog planes, probes) is written
//   once and composed with any method: concatenate the visibility module before the receiver.
//   Edit the group number in one line to fit an engine's layout. s, ds_dx, ds_dy, depth_gradient, depth_bias
//   as cssm2_lookup.wgsl; explicit derivatives, so it is valid in any control flow and stage.

@group(3) @binding(0) var cssm2_shadow_map: texture_2d<f32>;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return cssm2_visibility_grad(cssm2_shadow_map, s, ds_dx, ds_dy, depth_gradient, depth_bias);
}
