// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_opaque_color.wgsl: pass module (fragment stage). CSSM2 steps 2-6 in one pass: opaque
// casters write their depth into the depth buffer and into all four channels of the colour
// target at once, so no full-screen copy is needed. After the depth test each texel's colour is
// the nearest opaque depth, exactly what the copy (cssm2_copy_depth.wgsl) leaves there.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 3-6 (render opaque
//   surfaces with depth write; copy depth to all colour channels).
// requires: none
// composes-with: caster_mesh.wgsl (concatenated before this file: vs_caster_mesh_position)
// provides:
//   @fragment fn fs_cssm2_opaque_color(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f
// bindings: those of caster_mesh.wgsl's vs_caster_mesh_position (groups 0 and 1).
// pipeline: vs_caster_mesh_position (positions only), depth write on, compare Less, the colour
//   target cleared to 1.0, no blending. It costs a colour write per opaque fragment instead of a
//   full-screen pass: cheaper when the casters cover the map with little overdraw (measured in
//   docs/results.md).
// conventions: see shadow_space.wgsl. frag_coord.z is the fragment's light depth.

@fragment
fn fs_cssm2_opaque_color(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f {
    return vec4f(frag_coord.z);
}
