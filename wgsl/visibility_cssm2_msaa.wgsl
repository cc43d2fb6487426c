// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_cssm2_msaa.wgsl: bindings. CSSM2-MSAA's multisampled map at the receivers' shadow
// group and its shadow_visibility (the contract: visibility_cssm2.wgsl).
// Paper: McGuire & Enderton 2011, sec. 3.4 (eq. 2-4), sec. 3.5 (MSAA generation).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl cssm2_msaa_lookup.wgsl
// conventions: see visibility_cssm2.wgsl and cssm2_msaa_lookup.wgsl. Not in WebGPU compatibility
//   mode (no multisampled Rgba16Float, no sample_mask to build the map).

@group(3) @binding(0) var cssm2_msaa_shadow_map: texture_multisampled_2d<f32>;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return cssm2_msaa_visibility_grad(cssm2_msaa_shadow_map, s, ds_dx, ds_dy, depth_gradient, depth_bias);
}
