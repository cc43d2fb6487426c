// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_caster.wgsl: the vertex side shared by every pass that renders casters from the light:
// uniform and vertex layouts, and the object -> world -> light-clip transform.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap step 1 ("set the projection
//   matrix from the light's viewpoint"); the same transform serves every baseline's depth pass.
// requires: none
// provides:
//   struct ShadowPassUniforms { light_from_world: mat4x4f, seed: u32 }
//   struct DrawUniforms { world_from_object: mat4x4f }
//   struct CasterVertex { @location(0) position, @location(1) normal, @location(2) uv }
//   struct CasterVaryings { @builtin(position) clip_position, @location(0) world_position, @location(1) uv }
//   fn shadow_caster_transform(shadow_uniforms: ShadowPassUniforms, draw: DrawUniforms, v: CasterVertex) -> CasterVaryings
// bindings: none (library module); pass modules bind ShadowPassUniforms at @group(0) @binding(0)
//   and DrawUniforms at @group(1) @binding(0).
// conventions: see shadow_space.wgsl. Vertex buffer: one interleaved stream of 32-byte vertices,
//   position vec3f at offset 0, normal vec3f at 12, uv vec2f at 24 (UV origin top-left). A pass
//   that reads fewer attributes uses the same buffer layout.

struct ShadowPassUniforms {
    light_from_world: mat4x4f,
    // Per-frame seed of the stochastic decision (stochastic_hash.wgsl); unused by opaque passes.
    seed: u32,
}

struct DrawUniforms {
    world_from_object: mat4x4f,
}

struct CasterVertex {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec2f,
}

struct CasterVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) uv: vec2f,
}

fn shadow_caster_transform(shadow_uniforms: ShadowPassUniforms, draw: DrawUniforms, v: CasterVertex) -> CasterVaryings {
    let world = draw.world_from_object * vec4f(v.position, 1.0);
    var out: CasterVaryings;
    out.clip_position = shadow_uniforms.light_from_world * world;
    out.world_position = world.xyz / world.w;
    out.uv = v.uv;
    return out;
}
