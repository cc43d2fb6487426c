// SPDX-License-Identifier: MIT OR Apache-2.0
// cssm2_copy_depth.wgsl: pass module. Copies the opaque depth buffer into all four channels of the
// CSSM2 colour target, so that the translucent pass can min-blend against it.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 5-6 ("enable colour
//   write, disable depth write; copy depth to all colour channels by rendering a large quad").
// requires: fullscreen_triangle.wgsl
// provides:
//   @vertex fn vs_cssm2_copy_depth(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f
//   @fragment fn fs_cssm2_copy_depth(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f
// bindings:
//   @group(0) @binding(0) var opaque_depth: texture_2d<f32>   (fragment; the opaque pass's depth
//                          texture bound with sample type unfilterable-float, which WebGPU allows
//                          for depth formats; unlike texture_depth_2d it also translates to GLSL)
// pipeline: 3 vertices, no blending (plain replace), no depth attachment: run it in a render pass
//   of its own, after the opaque pass and before the translucent one. (WebGPU allows sampling a
//   depth texture that is attached read-only, which would merge this pass into the translucent
//   one, but wgpu's GL backend refuses it.) Colour target Rgba16Float by default (Rgb10a2Unorm,
//   Rgba32Float also work), the same size as the depth buffer.
// conventions: see shadow_space.wgsl. One fragment per texel: frag_coord.xy is the texel centre.

@group(0) @binding(0) var opaque_depth: texture_2d<f32>;

@vertex
fn vs_cssm2_copy_depth(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_cssm2_copy_depth(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f {
    let depth = textureLoad(opaque_depth, vec2i(floor(frag_coord.xy)), 0).r;
    return vec4f(depth);
}
