// SPDX-License-Identifier: MIT OR Apache-2.0
// visibility_cssm2_tiled.wgsl: bindings. CSSM2 with lookups that skip (cssm2_tiles.wgsl): where
// no tile within the taps' reach is marked, the opaque depth map and the 9-tap hardware PCF;
// elsewhere the 13 single taps of the colour map.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4; sec. 4.2 (9-tap PCF).
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl pcf9_lookup.wgsl cssm2_tiles.wgsl
// conventions: see visibility_cssm2.wgsl (the contract), cssm2_tiles.wgsl and pcf9_lookup.wgsl.
//   cssm2_opaque_depth: the depth target of CSSM2's opaque pass (cleared to 1.0 where the scene
//   has no opaque caster); cssm2_tile_marks: the marks cssm2_translucent_tiled.wgsl wrote, bound
//   read-only here. The skip is uniform over a tile's receivers, so neighbouring pixels branch
//   alike.

@group(3) @binding(0) var cssm2_shadow_map: texture_2d<f32>;
@group(3) @binding(1) var cssm2_opaque_depth: texture_depth_2d;
@group(3) @binding(2) var cssm2_compare_sampler: sampler_comparison;
@group(3) @binding(3) var<storage, read> cssm2_tile_marks: array<u32>;

// The constant depth bias of the PCF path: its map is Depth32Float, not the colour target
// whose quantisation depth_bias covers (Rgba16Float's is about 60 times larger), so the kit's
// rule for 32-bit depth (2 steps, at least 2^-16; docs/stability.md) instead of depth_bias.
override CSSM2_OPAQUE_DEPTH_BIAS: f32 = 1.0 / 65536.0;

// True when a stochastic caster's fragment landed in a tile the lookup at s could read: the
// (at most 2 x 2, CSSM2_TILE_TEXELS >= 2 CSSM2_TILE_REACH) tiles within the taps' reach.
fn cssm2_tiles_marked(s: vec3f) -> bool {
    let size = textureDimensions(cssm2_shadow_map);
    let range = cssm2_tile_range(s.xy * vec2f(size), size);
    let row = cssm2_tiles_per_row(size.x);
    return (cssm2_tile_marks[range.y * row + range.x] | cssm2_tile_marks[range.y * row + range.z]
        | cssm2_tile_marks[range.w * row + range.x] | cssm2_tile_marks[range.w * row + range.z]) != 0u;
}

fn shadow_visibility(s: vec3f, ds_dx: vec2f, ds_dy: vec2f, depth_gradient: vec2f, depth_bias: f32) -> vec3f {
    if (!shadow_coord_in_map(s)) {
        return vec3f(1.0);
    }
    if (!cssm2_tiles_marked(s)) {
        return vec3f(pcf9_visibility(cssm2_opaque_depth, cssm2_compare_sampler, s, depth_gradient, CSSM2_OPAQUE_DEPTH_BIAS));
    }
    return cssm2_visibility_grad(cssm2_shadow_map, s, ds_dx, ds_dy, depth_gradient, depth_bias);
}
