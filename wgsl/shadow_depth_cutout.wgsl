// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_depth_cutout.wgsl: pass (fragment stage). Translucent casters into a plain depth map as
// opaque wherever they have any coverage: Williams 78 with cut-outs kept as holes (alpha-tested
// foliage, particles' quads); glass and screens block like stone.
// Paper: McGuire & Enderton 2011, sec. 4 (Wil78, "the Wil78 algorithm for opaque shadows a
//   baseline"); Williams 1978.
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl
// composes-with: caster_*.wgsl (concatenated before this file: the vertex stage and the caster)
// pipeline: depth only, depth write on, compare Less, cull none, after the opaque casters.
// conventions: see shadow_space.wgsl. Discards where coverage is 0 (a hole), keeps the rest.

@fragment
fn fs_shadow_depth_cutout(in: CasterVaryings) {
    if (caster_translucency(in).coverage <= 0.0) {
        discard;
    }
}
