// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_translucent_tiled.wgsl: pass (fragment stage). cssm2_translucent.wgsl's pass that also
// marks the tile of every fragment that reaches the decision (cssm2_tiles.wgsl), for the lookups
// that skip (visibility_cssm2_tiled.wgsl).
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 7-8.
// requires: cssm2_translucent.wgsl cssm2_tiles.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: as cssm2_translucent.wgsl; the marks buffer (STORAGE, 4 bytes per tile) cleared to 0
//   before the pass. A fragment marks its tile whether or not this frame's xi stops the photon,
//   so the marks do not flicker with the seed; holes (coverage 0) mark nothing. A fragment shader
//   that writes storage may run before the depth test rejects it (no early depth test), so
//   fragments hidden behind opaque casters can mark their tiles too: more 13-tap lookups, never
//   a wrong one.
// conventions: see cssm2_tiles.wgsl.

// The map's width in texels (the tile grid's row length follows from it).
struct Cssm2TileGrid {
    map_width: u32,
}

@group(3) @binding(0) var<storage, read_write> cssm2_tile_marks: array<atomic<u32>>;
@group(3) @binding(1) var<uniform> cssm2_tile_grid: Cssm2TileGrid;

@fragment
fn fs_cssm2_translucent_tiled(in: CasterVaryings) -> @location(0) vec4f {
    let color = cssm2_translucent_color(in);
    if (all(color == vec4f(1.0))) {
        discard;
    }
    let tile = cssm2_tile_index(vec2u(in.clip_position.xy), cssm2_tile_grid.map_width);
    atomicStore(&cssm2_tile_marks[tile], 1u);
    return color;
}
