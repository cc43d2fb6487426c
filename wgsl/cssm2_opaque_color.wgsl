// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_opaque_color.wgsl: pass (fragment stage). CSSM2's opaque steps in one pass: opaque
// casters write their depth into the depth buffer and all four colour channels at once, leaving
// what the copy (cssm2_copy_depth.wgsl) would, without its full-screen pass.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 3-6 (render opaque
//   surfaces with depth write; copy depth to all colour channels).
// requires: none
// composes-with: caster_mesh.wgsl (concatenated before this file: vs_caster_mesh_position)
// pipeline: vs_caster_mesh_position, depth write on, compare Less, the colour target cleared to
//   1.0, no blending: a colour write per opaque fragment instead of a full-screen pass.
// conventions: see shadow_space.wgsl. frag_coord.z is the fragment's light depth.

@fragment
fn fs_cssm2_opaque_color(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f {
    return vec4f(frag_coord.z);
}
