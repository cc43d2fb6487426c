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
// pipeline: 3 vertices, no blending (plain replace). The opaque depth texture may stay attached as
//   a read-only depth attachment of the same render pass (WebGPU allows a read-only depth
//   attachment to be sampled), with depth compare Always and depth write off, so the copy and the
//   translucent draws share one pass. Colour target Rgba16Float by default (Rgb10a2Unorm,
//   Rgba32Float also work), same size as the depth buffer.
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
