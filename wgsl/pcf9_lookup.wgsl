// SPDX-License-Identifier: MIT OR Apache-2.0
// pcf9_lookup.wgsl: library. The paper's 9-tap percentage-closer filter for depth maps: hardware
// comparison taps (bilinear PCF) at the centre and at a 2-texel radius every 45 degrees; used by
// Williams 78, End10, Gos04 / Fil09 (depth part) and CSSM1.
// Paper: McGuire & Enderton 2011, sec. 4.2 ("9 bilinear taps placed at the center and at a
//   2-texel radius in 45 degree intervals"); sec. 3.2 (shadow2D); Reeves et al. 1987 (PCF).
// requires: shadow_space.wgsl
// conventions: see shadow_space.wgsl (receiver-plane reach: 1 texel). Bind a texture_depth_2d (or
//   _array) and a comparison sampler: compare Less, linear min/mag, clamp-to-edge. The taps use
//   textureSampleCompareLevel (level 0): valid in every stage and any control flow.

const PCF9_TAP_COUNT: u32 = 9u;

// Centre, then radius 2 texels at 0, 45, ..., 315 degrees.
fn pcf9_tap_offset(i: u32) -> vec2f {
    const d = 1.41421356;
    const taps = array<vec2f, 9>(
        vec2f(0.0, 0.0),
        vec2f(2.0, 0.0), vec2f(d, d), vec2f(0.0, 2.0), vec2f(-d, d),
        vec2f(-2.0, 0.0), vec2f(-d, -d), vec2f(0.0, -2.0), vec2f(d, -d),
    );
    return taps[min(i, PCF9_TAP_COUNT - 1u)];
}

// Fraction of the light reaching the receiver, in [0, 1].
fn pcf9_visibility(depth_map: texture_depth_2d, compare_sampler: sampler_comparison, s: vec3f, depth_gradient: vec2f, depth_bias: f32) -> f32 {
    if (!shadow_coord_in_map(s)) {
        return 1.0;
    }
    let size = vec2f(textureDimensions(depth_map));
    let plane = shadow_receiver_plane(s, depth_gradient, size, 1.0, depth_bias);
    var lit = 0.0;
    for (var i = 0u; i < PCF9_TAP_COUNT; i++) {
        let offset = pcf9_tap_offset(i);
        let depth = shadow_tap_depth(plane, offset);
        lit += textureSampleCompareLevel(depth_map, compare_sampler, s.xy + offset / size, depth);
    }
    return lit / f32(PCF9_TAP_COUNT);
}

// The same filter on one layer of a depth-map array (CSSM1: one layer per wavelength).
fn pcf9_visibility_layer(depth_maps: texture_depth_2d_array, compare_sampler: sampler_comparison, layer: u32, s: vec3f, depth_gradient: vec2f, depth_bias: f32) -> f32 {
    if (!shadow_coord_in_map(s)) {
        return 1.0;
    }
    let size = vec2f(textureDimensions(depth_maps));
    let plane = shadow_receiver_plane(s, depth_gradient, size, 1.0, depth_bias);
    var lit = 0.0;
    for (var i = 0u; i < PCF9_TAP_COUNT; i++) {
        let offset = pcf9_tap_offset(i);
        let depth = shadow_tap_depth(plane, offset);
        lit += textureSampleCompareLevel(depth_maps, compare_sampler, s.xy + offset / size, layer, depth);
    }
    return lit / f32(PCF9_TAP_COUNT);
}
