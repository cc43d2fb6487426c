// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_copy_depth_msaa.wgsl: pass module. The multisampled form of cssm2_copy_depth.wgsl: copies
// each sample of a multisampled opaque depth buffer into the same sample of the multisampled
// CSSM2 colour target (CSSM2-MSAA, sec. 3.5).
// Paper: McGuire & Enderton 2011, sec. 3.3 steps 5-6, sec. 3.5 ("Hardware Anti-Aliasing").
// requires: fullscreen_triangle.wgsl
// provides:
//   @vertex fn vs_cssm2_copy_depth_msaa(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f
//   @fragment fn fs_cssm2_copy_depth_msaa(@builtin(position) frag_coord: vec4f, @builtin(sample_index) sample: u32) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var opaque_depth: texture_multisampled_2d<f32>   (fragment; the opaque
//                          multisampled depth texture bound with sample type unfilterable-float)
// pipeline: 3 vertices, multisample count as the textures (4 in the harness), no blending, no
//   depth attachment. Reading @builtin(sample_index) runs the shader once per sample, so each
//   sample gets its own depth.
// conventions: see shadow_space.wgsl.

@group(0) @binding(0) var opaque_depth: texture_multisampled_2d<f32>;

@vertex
fn vs_cssm2_copy_depth_msaa(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_cssm2_copy_depth_msaa(@builtin(position) frag_coord: vec4f, @builtin(sample_index) sample: u32) -> @location(0) vec4f {
    return vec4f(textureLoad(opaque_depth, vec2i(floor(frag_coord.xy)), i32(sample)).r);
}
