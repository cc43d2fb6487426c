// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_depth_opaque.wgsl: pass module. Renders opaque casters into the light's depth buffer
// (depth only, no colour); the opaque half of CSSM2 and the depth map of Williams-style baselines.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap steps 2-4 ("disable colour
//   write, enable depth write, render all opaque surfaces").
// requires: shadow_caster.wgsl
// provides:
//   @vertex fn vs_shadow_depth_opaque(v: CasterVertex) -> @builtin(position) vec4f
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex)
//   @group(1) @binding(0) var<uniform> draw: DrawUniforms                (vertex)
// pipeline: no fragment stage; depth format Depth32Float (or Depth24Plus), depth write on,
//   compare Less, cleared to 1.0. Cull none, so thin and single-sided casters still cast.
// conventions: see shadow_space.wgsl.

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;

@vertex
fn vs_shadow_depth_opaque(v: CasterVertex) -> @builtin(position) vec4f {
    return shadow_caster_transform(shadow_pass, draw, v).clip_position;
}
