// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm_three_translucent.wgsl: the caster half of cssm-kit/three as one function for three.js's
// wgslFn (and, through naga's GLSL backend, glslFn): the colour one translucent fragment writes
// into the MIN-blended CSSM2 map.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 7-8, eq. 1
//   (cssm2_decision.wgsl).
// requires: cssm2_decision.wgsl
// conventions: z is the fragment's light depth (clip z / w in the kit's light clip space); one xi
//   for the three channels (the kit's default, CSSM2_XI = 1).
fn cssm_three_translucent(world_position: vec3f, z: f32, transmission: vec3f, coverage: f32, seed: u32) -> vec4f {
    return cssm2_translucent_depths(cssm2_xi(world_position, seed, true), z, transmission, coverage);
}
