// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm_three_visibility.wgsl: the receiver half of cssm-kit/three as one function for three.js's
// wgslFn (and, through naga's GLSL backend, glslFn): the light's visibility I / L through the CSSM2
// map at a receiver's light-clip position, the 13-tap lookup with screen derivatives.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4 (cssm2_lookup.wgsl).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// conventions: light_clip in the kit's light clip space (shadow_space.wgsl: WebGPU z in [0, 1]);
//   on WebGL2 the node negates y first, since there texel row 0 is the map's bottom. Calls
//   dpdx / dpdy: uniform control flow of a fragment shader only.
fn cssm_three_visibility(shadow_map: texture_2d<f32>, light_clip: vec4f, depth_bias: f32) -> vec3f {
    return cssm2_shadowed_light_color(shadow_map, shadow_coord_from_light_clip(light_clip), vec3f(1.0), depth_bias);
}
