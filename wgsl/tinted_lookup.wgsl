// SPDX-License-Identifier: MIT OR Apache-2.0
// tinted_lookup.wgsl: library. Lookup of the "opaque depth map + transmittance colour map"
// baselines, Gosselin et al. 2004 (all transmitters) and StarCraft II (Filion and McNaughton 2008:
// those nearer the light than the opaque depth): each of the 9 PCF taps multiplies its depth test
// by the colour map at the same place.
// Paper: McGuire & Enderton 2011, sec. 2 (Gos04, Fil09) and sec. 4 (Figure 4, Table 1).
// requires: shadow_space.wgsl pcf9_lookup.wgsl
// conventions: see shadow_space.wgsl. color_map: the product of transmitted fractions (rgb),
//   cleared to 1; color_sampler: linear, clamp-to-edge. The colour map has no depth, so a receiver
//   in front of a transmitter is tinted too (Gos04's known error) and Fil09 tints a translucent
//   receiver by its own colour: the methods' behaviour, kept on purpose for comparisons.

fn tinted_visibility(depth_map: texture_depth_2d, compare_sampler: sampler_comparison, color_map: texture_2d<f32>, color_sampler: sampler, s: vec3f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    let size = vec2f(textureDimensions(depth_map));
    let plane = shadow_receiver_plane(s, depth_gradient, size, 1.0, depth_bias);
    var lit = vec3f(0.0);
    for (var i = 0u; i < PCF9_TAP_COUNT; i++) {
        let offset = pcf9_tap_offset(i);
        let uv = s.xy + offset / size;
        let depth = shadow_tap_depth(plane, offset);
        let depth_test = textureSampleCompareLevel(depth_map, compare_sampler, uv, depth);
        lit += depth_test * textureSampleLevel(color_map, color_sampler, uv, 0.0).rgb;
    }
    return lit / f32(PCF9_TAP_COUNT);
}
