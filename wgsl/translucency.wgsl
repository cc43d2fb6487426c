// SPDX-License-Identifier: MIT OR Apache-2.0
// translucency.wgsl: library. The probabilistic coloured translucency model that unifies partial
// coverage and transmission.
// Paper: McGuire & Enderton 2011, sec. 3.1, eq. 1: rho_lambda = (1 - t_lambda) * alpha, the
//   probability that a photon of wavelength lambda that hits the triangle is absorbed or
//   reflected (not transmitted).
// requires: none
// conventions:
//   alpha          coverage P(S | A) in [0, 1] (MTL `d`, times `map_d`): the fraction of the
//                  triangle that is surface; 0 = a cut-out hole, 1 = fully covered.
//   transmission   t_lambda = P(T | S) in [0, 1] per channel (MTL `Tf`): 0 = opaque, 1 = clear.
//   Both may vary per material or texel. Inputs are clamped to [0, 1], so out-of-range art cannot
//   give a probability outside it; WGSL leaves clamp(NaN) indeterminate, so reject NaN before it
//   reaches the GPU (the harness refuses NaN materials at load time).

// A caster's per-material translucency, laid out for a uniform buffer (32 bytes). Casters
// multiply alpha by their coverage texture, read at uv * coverage_transform.xy +
// coverage_transform.zw (MTL -s / -o; (1, 1, 0, 0) for none).
struct CasterMaterial {
    // t per channel in [0, 1] (MTL Tf).
    transmission: vec3f,
    // Coverage in [0, 1] (MTL d, or 1 - Tr).
    alpha: f32,
    coverage_transform: vec4f,
}

// Eq. 1 for RGB (CSSM2): rho = (1 - t) * alpha per channel.
fn cssm_rho(alpha: f32, transmission: vec3f) -> vec3f {
    return (vec3f(1.0) - clamp(transmission, vec3f(0.0), vec3f(1.0))) * clamp(alpha, 0.0, 1.0);
}

// Eq. 1 for one wavelength (CSSM1, End10's monochrome coverage).
fn cssm_rho1(alpha: f32, transmission: f32) -> f32 {
    return (1.0 - clamp(transmission, 0.0, 1.0)) * clamp(alpha, 0.0, 1.0);
}
