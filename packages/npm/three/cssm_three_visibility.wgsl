// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm_three_visibility.wgsl: the receiver half of cssm-kit/three as one function for three.js's
// wgslFn (and, through naga's GLSL backend, glslFn): the light's visibility I / L through the CSSM2
// map at a receiver's light-clip position, the 13-tap lookup.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4 (cssm2_lookup.wgsl).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: light_clip in the kit's light clip space (shadow_space.wgsl: WebGPU z in [0, 1]);
//   on WebGL2 the node negates y first, since there texel row 0 is the map's bottom.
//   light_clip_dx, light_clip_dy: the light-clip steps of one pixel (the light matrix times the
//   screen derivatives of the world position, taken by the node in uniform control flow), so
//   this function may run in any control flow (three.js's cascades select inside a branch).
fn cssm_three_visibility(shadow_map: texture_2d<f32>, light_clip: vec4f, light_clip_dx: vec4f, light_clip_dy: vec4f, depth_bias: f32) -> vec3f {
    let s = shadow_coord_from_light_clip(light_clip);
    // First-order steps of s: exact for an orthographic light, dpdx's linearisation for a spot.
    let ds_dx = shadow_coord_from_light_clip(light_clip + light_clip_dx) - s;
    let ds_dy = shadow_coord_from_light_clip(light_clip + light_clip_dy) - s;
    return cssm2_visibility_grad(shadow_map, s, ds_dx.xy, ds_dy.xy, shadow_depth_gradient(ds_dx, ds_dy), depth_bias);
}
