// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_caster.wgsl: library. What every pass that renders casters from the light shares: the
// per-pass and per-draw uniforms, the translucency a caster hands the pass, the world ->
// light-clip transform.
// Paper: McGuire & Enderton 2011, sec. 3.3, CSSM2 generateShadowMap step 1 ("set the projection
//   matrix from the light's viewpoint"); the same transform serves every baseline's depth pass.
// requires: shadow_space.wgsl
// conventions: see shadow_space.wgsl. A caster pass is a caster source (caster_mesh.wgsl,
//   caster_particles.wgsl, or an engine's own) followed by a pass module (cssm2_translucent.wgsl,
//   ...). The source defines the vertex entry point, struct CasterVaryings (at least
//   @builtin(position) clip_position and world_position: vec3f), fn caster_translucency(in:
//   CasterVaryings) -> CasterSample and fn caster_depth(in: CasterVaryings) -> f32; the pass, the
//   fragment entry point. shadow_pass_binding.wgsl binds ShadowPassUniforms at @group(0)
//   @binding(0), caster_mesh.wgsl DrawUniforms at @group(1) @binding(0). Mesh vertex stream: one
//   interleaved buffer of 32-byte vertices: position vec3f at offset 0, normal vec3f at 12, uv
//   vec2f at 24 (UV origin top-left).

struct ShadowPassUniforms {
    light_from_world: mat4x4f,
    // w = 0: xyz is the unit vector towards a directional light; w = 1: xyz is a spot light's
    // position. Light-facing billboards (caster_particles.wgsl) read it; meshes do not.
    light_position: vec4f,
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

// What a caster lets through at one fragment (eq. 1's inputs): t per channel and coverage alpha,
// both in [0, 1].
struct CasterSample {
    transmission: vec3f,
    coverage: f32,
}

fn shadow_caster_clip(shadow_uniforms: ShadowPassUniforms, world_position: vec3f) -> vec4f {
    return shadow_uniforms.light_from_world * vec4f(world_position, 1.0);
}

// Unit vector from world_position towards the light.
fn shadow_caster_to_light(shadow_uniforms: ShadowPassUniforms, world_position: vec3f) -> vec3f {
    if (shadow_uniforms.light_position.w > 0.5) {
        return normalize(shadow_uniforms.light_position.xyz - world_position);
    }
    return shadow_uniforms.light_position.xyz;
}
