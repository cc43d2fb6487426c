// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_decision.wgsl: library. CSSM2's stochastic decision for one translucent fragment as plain
// functions of plain values, for passes that are not written as a kit caster source (three.js's
// wgslFn, an engine's own material system): the colour a fragment writes under MIN blending.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 7-8 ("let each
//   fragment's colour be max(z, (xi > rho))"), rho from eq. 1 (translucency.wgsl), xi a hash of
//   the world position (stochastic_hash.wgsl).
// requires: translucency.wgsl stochastic_hash.wgsl
// conventions: z is the fragment's light depth (clip z / w, 0 near, 1 far: shadow_space.wgsl).
//   The test xi >= rho with xi on [0, 1) gives P(pass) = 1 - rho exactly at both ends (the
//   paper's xi > rho on [0, 1] is equal in expectation).

// xi of a fragment at world_position in frame `seed`: with `one_for_all` one xi for the three
// channels (the kit's default, CSSM2_XI = 1 of cssm2_translucent.wgsl: each channel's expectation
// and variance unchanged, but the decisions nest, so the noise is in brightness, not hue), else
// one per channel (the paper's).
fn cssm2_xi(world_position: vec3f, seed: u32, one_for_all: bool) -> vec3f {
    let xi = cssm_xi(world_position, seed);
    return select(xi, vec3f(xi.x), one_for_all);
}

// xi for accumulation over frames (CSSM2_XI = 3): one xi for the three channels, a hash of the
// world position alone, rotated each frame by the golden ratio (a Cranley-Patterson rotation by
// the Kronecker sequence frame / phi, mod 1), so a texel's decisions over consecutive frames are
// stratified and their mean converges as 1 / n rather than 1 / sqrt(n); `frame` is the frame
// index (pass it where the seed goes). Integer arithmetic on the 24-bit xi (2654435769 is
// 2^32 / phi), so every backend gives the same bits.
fn cssm2_xi_golden(world_position: vec3f, frame: u32) -> f32 {
    let base = u32(cssm_xi(world_position, 0u).x * 16777216.0);
    let rotated = (base + ((frame * 2654435769u) >> 8u)) & 0xffffffu;
    return f32(rotated) * (1.0 / 16777216.0);
}

// The fragment's colour under MIN blending: per channel its depth z where the photon is stopped,
// 1 where it passes; alpha z. A hole (coverage 0) gives vec4f(1.0), which MIN ignores (discard it
// to save the blend).
fn cssm2_translucent_depths(xi: vec3f, z: f32, transmission: vec3f, coverage: f32) -> vec4f {
    if (coverage <= 0.0) {
        return vec4f(1.0);
    }
    let rho = cssm_rho(coverage, transmission);
    let transmitted = select(vec3f(0.0), vec3f(1.0), xi >= rho);
    return vec4f(max(vec3f(z), transmitted), z);
}
