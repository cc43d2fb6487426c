// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_pass_binding.wgsl: bindings. The one binding every caster pass shares, the light's
// per-pass uniforms: caster sources and pass modules both require it, so it is declared once.
// Paper: McGuire & Enderton 2011, sec. 3.3 (generateShadowMap: one light, one projection).
// requires: shadow_caster.wgsl
// conventions: see shadow_caster.wgsl.

@group(0) @binding(0) var<uniform> shadow_pass: ShadowPassUniforms;
