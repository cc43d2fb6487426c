// SPDX-License-Identifier: MIT OR Apache-2.0
// stochastic_depth.wgsl: pass (fragment stage). Stochastic transparency shadow depth: a
// translucent caster writes depth only where its random screen-door decision stops the photon
// and is discarded elsewhere; one wavelength per pass (CSSM1: once per wavelength, each into its
// own layer; End10: once, monochrome).
// Paper: McGuire & Enderton 2011, sec. 3.2 (CSSM1 generateShadowMap: "render all surfaces;
//   discard fragments with xi_lambda > rho_lambda"); Enderton et al. 2010 (stochastic
//   transparency shadow maps); eq. 1 via translucency.wgsl.
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl stochastic_hash.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: depth only (no colour target), depth write on, compare Less, cull none; opaque
//   casters first into the same depth buffer (caster_mesh.wgsl's vs_caster_mesh_position).
// conventions: see shadow_space.wgsl. This pass's t is dot(t_rgb, transmission_weights): CSSM1
//   gives the one-hot weight of the wavelength's RGB band (box rule; spectral materials bind their
//   t at that wavelength in every channel), End10 (1/3, 1/3, 1/3). `stream` picks an independent
//   xi per wavelength. Discards where xi >= rho, so P(depth written) = rho exactly.

struct StochasticDepthPass {
    transmission_weights: vec3f,
    stream: u32,
}

@group(3) @binding(0) var<uniform> stochastic_depth_pass: StochasticDepthPass;

@fragment
fn fs_stochastic_depth(in: CasterVaryings) {
    let caster = caster_translucency(in);
    let t = dot(caster.transmission, stochastic_depth_pass.transmission_weights);
    let rho = cssm_rho1(caster.coverage, t);
    if (cssm_xi1(in.world_position, shadow_pass.seed, stochastic_depth_pass.stream) >= rho) {
        discard;
    }
}
