// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_pcf9.wgsl: bindings. One depth shadow map (Williams 78, End10) at the receivers'
// shadow group, filtered by the paper's 9-tap PCF (the contract: visibility_cssm2.wgsl).
// Paper: McGuire & Enderton 2011, sec. 2 and 4.2 (the baselines' filter).
// requires: shadow_space.wgsl pcf9_lookup.wgsl
// conventions: see visibility_cssm2.wgsl and pcf9_lookup.wgsl. pcf9_compare_sampler: compare
//   Less, linear, clamp. Colourless: the same value in every channel.

@group(3) @binding(0) var pcf9_depth_map: texture_depth_2d;
@group(3) @binding(1) var pcf9_compare_sampler: sampler_comparison;

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    return vec3f(pcf9_visibility(pcf9_depth_map, pcf9_compare_sampler, s, depth_gradient, depth_bias));
}
