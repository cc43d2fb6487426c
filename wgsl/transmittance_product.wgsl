// SPDX-License-Identifier: MIT OR Apache-2.0
// transmittance_product.wgsl: pass (fragment stage). Multiplies each translucent caster's
// expected transmitted fraction 1 - rho = 1 - (1 - t) alpha into a colour map cleared to 1: the
// colour buffer of Gosselin et al. 2004 (every transmitter) and of StarCraft II (Filion and
// McNaughton 2008: only those nearer the light than the opaque caster).
// Paper: McGuire & Enderton 2011, sec. 2 ("the shadow color buffer is the product of all
//   transmissive surfaces closer to the light than the opaque depth"), sec. 4 (Figure 4b).
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: blend dst * src (factors Zero, Src) on an Rgba8Unorm map (the paper's 8 bits per
//   channel) cleared to (1, 1, 1, 1); cull none. Gos04: no depth attachment. Fil09: the opaque
//   depth attached read-only, compare Less.
// conventions: see shadow_space.wgsl. Deterministic (no xi): the expected transmission.

@fragment
fn fs_transmittance_product(in: CasterVaryings) -> @location(0) vec4f {
    let caster = caster_translucency(in);
    return vec4f(vec3f(1.0) - cssm_rho(caster.coverage, caster.transmission), 1.0);
}
