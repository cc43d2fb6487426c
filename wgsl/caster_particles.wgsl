// SPDX-License-Identifier: MIT OR Apache-2.0
// caster_particles.wgsl: pass (caster source) for billboard particles: in every shadow pass each
// is a quad facing the light (a camera-facing one would be edge-on), with per-particle t and
// alpha times the texture's coverage, so smoke and coloured sprites both follow eq. 1.
// Paper: McGuire & Enderton 2011, sec. 3.1 eq. 1, Figure 6 ("a particle system of opaque,
//   partially-covering fog modeled with texture-mapped billboards").
// requires: shadow_space.wgsl shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl stochastic_hash.wgsl particle_billboard.wgsl particle_bindings.wgsl
// pipeline: PARTICLE_VERTEX_COUNT vertices per instance, one instance per particle, from an
//   instance-rate buffer of ParticleInstance (two vec4f, locations 0 and 1); cull none.
// conventions: see particle_billboard.wgsl. With particle_system.depth_spread = 1, caster_depth is
//   drawn uniformly inside the particle's sphere along the light (from a hash independent of xi)
//   instead of the quad's planar depth; only passes that store depth as a colour (CSSM2,
//   CSSM2-MSAA) read it, depth-buffer passes keep the planar depth.

struct CasterVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) uv: vec2f,
    @location(2) corner: vec2f,
    @location(3) @interpolate(flat) translucency: vec4f,
    // Half the sphere's depth extent at its centre, in light-depth units.
    @location(4) @interpolate(flat) depth_half_extent: f32,
}

@vertex
fn vs_caster_particles(@builtin(vertex_index) vertex_index: u32, particle: ParticleInstance) -> CasterVaryings {
    let center = particle.center_radius.xyz;
    let radius = particle.center_radius.w;
    let to_light = shadow_caster_to_light(shadow_pass, center);
    let basis = particle_basis(to_light);
    let corner = particle_corner(vertex_index);
    var out: CasterVaryings;
    out.world_position = center + radius * (basis * corner);
    out.clip_position = shadow_caster_clip(shadow_pass, out.world_position);
    out.uv = vec2f(0.5, -0.5) * corner + vec2f(0.5);
    out.corner = corner;
    out.translucency = particle.translucency;
    let near = shadow_coord_from_light_clip(shadow_caster_clip(shadow_pass, center + radius * to_light)).z;
    let far = shadow_coord_from_light_clip(shadow_caster_clip(shadow_pass, center - radius * to_light)).z;
    out.depth_half_extent = 0.5 * abs(far - near);
    return out;
}

fn caster_translucency(in: CasterVaryings) -> CasterSample {
    let coverage = in.translucency.a * textureSample(particle_texture, particle_sampler, in.uv).r;
    return CasterSample(in.translucency.rgb, coverage);
}

fn caster_depth(in: CasterVaryings) -> f32 {
    if (particle_system.depth_spread <= 0.0) {
        return in.clip_position.z;
    }
    // A stream of the hash no pass uses for its decisions (those use channels 0-2 and 0-23).
    let u = 2.0 * cssm_xi1(in.world_position, shadow_pass.seed, 977u) - 1.0;
    let offset = u * particle_system.depth_spread * in.depth_half_extent * particle_half_thickness(in.corner);
    return clamp(in.clip_position.z + offset, 0.0, 1.0);
}
