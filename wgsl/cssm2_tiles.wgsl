// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_tiles.wgsl: library. Lookups that skip: the CSSM2 map is cut into square tiles, the
// translucent pass marks every tile a stochastic caster's fragment lands in
// (cssm2_translucent_tiled.wgsl), and a lookup whose taps all lie in unmarked tiles reads the
// opaque depth map with the 9-tap hardware PCF instead of the 13 single taps
// (visibility_cssm2_tiled.wgsl): there the colour map equals the opaque depth, so Williams's
// filter is exact for it and costs what Williams's costs.
// Paper: McGuire & Enderton 2011, sec. 3.3 (the colour map holds the opaque depth wherever no
//   translucent fragment wrote) and sec. 4.2 (the 9-tap PCF of the opaque baselines).
// requires: none
// conventions: tile (i, j) covers texels [i T, (i + 1) T) x [j T, (j + 1) T), T =
//   CSSM2_TILE_TEXELS; marks are one u32 per tile, row-major, ceil(width / T) per row, cleared to
//   0 before the translucent pass. A lookup checks every tile within CSSM2_TILE_REACH texels of
//   its centre: the 13 taps' 7-texel radius, the jitter's 2 and the texel a tap reads; with
//   CSSM2_TILE_TEXELS >= 2 CSSM2_TILE_REACH (32 or more) those are at most 2 x 2 tiles.

override CSSM2_TILE_TEXELS: u32 = 32u;

const CSSM2_TILE_REACH: f32 = 10.0;

fn cssm2_tiles_per_row(map_width: u32) -> u32 {
    return (map_width + CSSM2_TILE_TEXELS - 1u) / CSSM2_TILE_TEXELS;
}

// The index of the tile holding texel (column, row).
fn cssm2_tile_index(texel: vec2u, map_width: u32) -> u32 {
    let tile = texel / CSSM2_TILE_TEXELS;
    return tile.y * cssm2_tiles_per_row(map_width) + tile.x;
}

// The first and last tile (inclusive) within CSSM2_TILE_REACH texels of s_texels, clamped to the
// map.
fn cssm2_tile_range(s_texels: vec2f, map_size: vec2u) -> vec4u {
    let last = (map_size - vec2u(1u)) / CSSM2_TILE_TEXELS;
    let lo = vec2u(clamp(floor(s_texels - CSSM2_TILE_REACH), vec2f(0.0), vec2f(map_size - vec2u(1u))));
    let hi = vec2u(clamp(floor(s_texels + CSSM2_TILE_REACH), vec2f(0.0), vec2f(map_size - vec2u(1u))));
    return vec4u(min(lo / CSSM2_TILE_TEXELS, last), min(hi / CSSM2_TILE_TEXELS, last));
}
