// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/visibility_none.wgsl: library (a visibility module without resources) of the
// harness: no shadow, visibility 1 everywhere, so a receiver's passes that look no shadow up (the
// shading points of `cssm accuracy`) compose without a shadow method.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor = L * visibility, here 1).
// requires: none
// conventions: the contract of every visibility_*.wgsl (see wgsl/visibility_cssm2.wgsl); group 3
//   stays empty.

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return vec3f(1.0);
}
