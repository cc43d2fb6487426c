// SPDX-License-Identifier: MIT OR Apache-2.0
// stochastic_hash.wgsl: library. The random vector xi of the stochastic shadow pass: a hash of
// the fragment's world-space position and a per-frame seed.
// Paper: McGuire & Enderton 2011, sec. 3.2: "xi is a vector of uniformly distributed random
//   numbers on [0, 1], which we compute by a hash of the fragment's world-space position,
//   following Enderton et al."
// requires: none
// conventions: integer arithmetic only (u32 wrap-around multiply, add, xor, shift), so the same
//   input bits give bit-identical xi on every backend and vendor (no fract(sin(x))). The position
//   enters as its IEEE-754 bits: xi is a pure function of (position, seed), so a fixed seed gives
//   a stable map; change it per frame to integrate noise over time. Each component is an
//   independent uniform variate on [0, 1) with 2^-24 resolution, one per colour channel (CSSM1
//   draws one per wavelength, the paper's xi_lambda).

// PCG3D, the 3-D permuted congruential hash of Jarzynski & Olano, "Hash Functions for GPU
// Rendering", JCGT 9(3), 2020: best quality per cost among the hashes tested there.
fn cssm_pcg3d(v_in: vec3u) -> vec3u {
    var v = v_in * 1664525u + vec3u(1013904223u);
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> vec3u(16u);
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// xi in [0, 1)^3 for a fragment at world_position in frame `seed`. Two PCG3D rounds with the
// seed mixed in between, so neighbouring positions and consecutive seeds decorrelate.
fn cssm_xi(world_position: vec3f, seed: u32) -> vec3f {
    let h = cssm_pcg3d(cssm_pcg3d(bitcast<vec3u>(world_position)) ^ vec3u(seed, seed ^ 0x9e3779b9u, seed ^ 0x7f4a7c15u));
    // The top 24 bits convert to f32 exactly, so xi < 1 always and xi = 0 is possible.
    return vec3f(h >> vec3u(8u)) * (1.0 / 16777216.0);
}

// One variate for wavelength `channel` (CSSM1's xi_lambda; End10 uses channel 0). Channel 0 equals
// cssm_xi(...).x; other channels re-seed, so any number of wavelengths stay independent.
fn cssm_xi1(world_position: vec3f, seed: u32, channel: u32) -> f32 {
    return cssm_xi(world_position, seed ^ (channel * 0x632be5abu)).x;
}

// xi stratified over the map's texels for one caster surface: the R2 low-discrepancy dither
// (Roberts 2018, "The unreasonable effectiveness of quasirandom sequences": texel . (1/g, 1/g^2)
// mod 1, g the plastic number; in 32-bit fixed point, so mod 1 is the wrap-around) rotated by one
// uniform variate per (surface_key, seed) (a Cranley-Patterson rotation). At each texel xi is
// uniform over seeds, so P(xi < rho) = rho as for cssm_xi; neighbouring texels of one surface
// spread evenly over [0, 1), so a lookup's taps average less noise; surfaces with different keys
// get independent rotations, which keeps stacked layers independent (same key: correlated).
fn cssm_xi_stratified(texel: vec2u, surface_key: vec3u, seed: u32) -> f32 {
    let dither = texel.x * 3242174889u + texel.y * 2447445414u;
    let rotation = cssm_pcg3d(cssm_pcg3d(surface_key) ^ vec3u(seed, seed ^ 0x9e3779b9u, 0x2545f491u)).x;
    return f32((dither + rotation) >> 8u) * (1.0 / 16777216.0);
}
