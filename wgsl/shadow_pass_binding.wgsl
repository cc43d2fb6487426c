// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_pass_binding.wgsl: the one binding every caster pass shares, the light's per-pass uniforms. Both
// caster sources and pass modules require it, so it is declared once in any composition.
// Paper: McGuire & Enderton 2011, sec. 3.3 (generateShadowMap: one light, one projection).
// requires: shadow_caster.wgsl
// provides:
//   var<uniform> shadow_pass: ShadowPassUniforms
// bindings:
//   @group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms   (vertex, fragment; 96 bytes)
// conventions: see shadow_caster.wgsl.

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
