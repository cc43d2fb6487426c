// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_jitter.wgsl: the derivative-scaled micro-offset that jitters every filter tap, so that a
// shadow-map texel magnified over many screen pixels shows single-pixel noise instead of blocks.
// Paper: McGuire & Enderton 2011, sec. 3.4, eq. 4:
//   delta(s_xy) = ([(5 s_xy) mod (2, 2)] - (1, 1)) / (6 (||ds_xy/dx||_1, ||ds_xy/dy||_1))
// requires: none
// provides:
//   const CSSM_MIN_FOOTPRINT_TEXELS: f32
//   fn cssm_jitter_texels(s_texels: vec2f, ds_dx_texels: vec2f, ds_dy_texels: vec2f) -> vec2f
// bindings: none (library module)
// conventions:
//   All quantities are in shadow-map texels (see shadow_space.wgsl): s_texels = s.xy * map_size,
//   ds_dx_texels = d(s_texels)/d(screen x), ds_dy_texels = d(s_texels)/d(screen y), that is the
//   screen-space derivatives of the texel coordinate (dpdx / dpdy, or analytic ones).
//   The paper's denominator grows with the pixel's footprint in the map, so the jitter is large
//   where the map is magnified and negligible where it is minified. It is unbounded as the
//   footprint goes to zero (or when a caller passes zero derivatives); the kit clamps each
//   footprint to at least CSSM_MIN_FOOTPRINT_TEXELS, which bounds |delta| by 2 texels per axis.
//   This clamp is ours, not the paper's.

const CSSM_MIN_FOOTPRINT_TEXELS: f32 = 1.0 / 12.0;

fn cssm_jitter_texels(s_texels: vec2f, ds_dx_texels: vec2f, ds_dy_texels: vec2f) -> vec2f {
    // Manhattan lengths of the two derivative vectors, as GLSL fwidth-style hardware provides.
    let footprint = vec2f(abs(ds_dx_texels.x) + abs(ds_dx_texels.y), abs(ds_dy_texels.x) + abs(ds_dy_texels.y));
    // Floor-based mod (GLSL mod), so the pattern stays continuous for negative coordinates too;
    // WGSL's % truncates toward zero.
    let p = 5.0 * s_texels;
    let noise = (p - 2.0 * floor(p * 0.5)) - vec2f(1.0);
    return noise / (6.0 * max(footprint, vec2f(CSSM_MIN_FOOTPRINT_TEXELS)));
}
