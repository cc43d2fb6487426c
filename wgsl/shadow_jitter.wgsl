// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_jitter.wgsl: library. The derivative-scaled micro-offset that jitters every filter tap,
// so that a magnified shadow-map texel shows single-pixel noise instead of blocks.
// Paper: McGuire & Enderton 2011, sec. 3.4, eq. 4:
//   delta(s_xy) = ([(5 s_xy) mod (2, 2)] - (1, 1)) / (6 (||ds_xy/dx||_1, ||ds_xy/dy||_1))
// requires: none
// conventions: in shadow-map texels (shadow_space.wgsl): s_texels = s.xy * map_size;
//   ds_dx_texels, ds_dy_texels: its screen derivatives (dpdx / dpdy, or analytic). The paper's
//   denominator grows with the pixel's footprint in the map (large jitter where the map is
//   magnified, negligible where minified) and is unbounded as the footprint, or a caller's
//   derivatives, go to zero: the kit clamps each footprint to at least CSSM_MIN_FOOTPRINT_TEXELS,
//   bounding |delta| by 2 texels per axis. The clamp is ours, not the paper's; so is the choice of
//   units for s (CSSM_JITTER, below).

const CSSM_MIN_FOOTPRINT_TEXELS: f32 = 1.0 / 12.0;

// The paper's units for the numerator's s are ambiguous: texels (0, the default) or the [0, 1]
// texture coordinate (1: then 5 s mod 2 barely changes across the map, so neighbouring pixels'
// taps land in the same texels); 2 turns the jitter off. Measured by `cssm measure jitter`
// (docs/accuracy.md): on a magnified view of scenes/building the texel reading leaves 18% of
// neighbouring penumbra pixels equal (blocks) against 85% for the other two, at an RMSE within 2%
// of theirs; elsewhere the three are within 0.5%. So texels are the default.
override CSSM_JITTER: u32 = 0u;

// The s of eq. 4's numerator for the CSSM_JITTER reading (callers pass both forms).
fn cssm_jitter_numerator(s_texels: vec2f, s_uv: vec2f) -> vec2f {
    return select(s_texels, s_uv, CSSM_JITTER == 1u);
}

// delta in texels; s_texels is eq. 4's numerator s (see cssm_jitter_numerator).
fn cssm_jitter_texels(s_texels: vec2f, ds_dx_texels: vec2f, ds_dy_texels: vec2f) -> vec2f {
    if (CSSM_JITTER == 2u) {
        return vec2f(0.0);
    }
    // Manhattan lengths of the two derivative vectors, as GLSL fwidth-style hardware provides.
    let footprint = vec2f(abs(ds_dx_texels.x) + abs(ds_dx_texels.y), abs(ds_dy_texels.x) + abs(ds_dy_texels.y));
    // Floor-based mod (GLSL mod), so the pattern stays continuous for negative coordinates too;
    // WGSL's % truncates toward zero.
    let p = 5.0 * s_texels;
    let noise = (p - 2.0 * floor(p * 0.5)) - vec2f(1.0);
    return noise / (6.0 * max(footprint, vec2f(CSSM_MIN_FOOTPRINT_TEXELS)));
}
