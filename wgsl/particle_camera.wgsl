// SPDX-License-Identifier: MIT OR Apache-2.0
// particle_camera.wgsl: pass (receiver). The camera pass of billboard particles through any
// method's visibility: camera-facing quads shadowed at their light-facing twin's point in the map
// (a particle never shadows itself; those lower along the light are shadowed by those above),
// with a soft-particle fade against the opaque scene behind.
// Paper: McGuire & Enderton 2011, Figure 6 and sec. 4.1 (particle smoke casting and receiving
//   coloured shadows; "the soft particle method ... can be used to conceal this artifact").
// requires: shadow_space.wgsl shadow_receiver.wgsl particle_billboard.wgsl particle_bindings.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// pipeline: PARTICLE_VERTEX_COUNT vertices per instance from the ParticleInstance stream, cull
//   none, depth test Less against the opaque depth, no depth write; scene_depth: a copy of the
//   camera's Depth32Float depth after the opaque pass, bound as unfilterable-float. Particles are
//   drawn far to near, each twice as translucent surfaces are (appendix): fs_particle_transmit
//   with blend dst * src (Zero, Src), then fs_particle_reflect(_vertex_lit) with One, One.
//   vs_particle + fs_particle_reflect look the shadow up per fragment (explicit derivatives of the
//   light-plane point); the _vertex_lit pair 4 times per particle, interpolated, at the 2-point
//   Gauss-Legendre nodes (corner / sqrt(3)): the four average a smooth light over the quad as its
//   area mean would, where samples at the corners would see only its rim.
// conventions: see shadow_receiver.wgsl and particle_billboard.wgsl. Lit isotropically:
//   albedo * (ambient + L * visibility) * coverage, coverage = alpha * texture * soft fade. Output
//   is linear radiance.

struct ParticleVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) uv: vec2f,
    @location(2) @interpolate(flat) translucency: vec4f,
    // Centre (xyz) and radius (w).
    @location(3) @interpolate(flat) center_radius: vec4f,
    // The light at this corner (vs_particle_vertex_lit only).
    @location(4) vertex_light: vec3f,
}

@group(0) @binding(0) var<uniform> view: ReceiverView;
@group(0) @binding(1) var scene_depth: texture_2d<f32>;

// 1 / sqrt(3): where the vertex-lit lookups sample, as a fraction of the way to each corner.
const PARTICLE_GAUSS_NODE: f32 = 0.57735027;

fn particle_camera_vertex(vertex_index: u32, particle: ParticleInstance) -> ParticleVaryings {
    let center = particle.center_radius.xyz;
    let radius = particle.center_radius.w;
    let basis = particle_basis(normalize(view.camera_position.xyz - center));
    let corner = particle_corner(vertex_index);
    var out: ParticleVaryings;
    out.world_position = center + radius * (basis * corner);
    out.clip_position = view.clip_from_world * vec4f(out.world_position, 1.0);
    out.uv = vec2f(0.5, -0.5) * corner + vec2f(0.5);
    out.translucency = particle.translucency;
    out.center_radius = particle.center_radius;
    out.vertex_light = vec3f(0.0);
    return out;
}

// The light reaching the particle at world point p of its camera-facing quad: looked up at the
// point of the light-facing quad the same light ray crosses, with the constant bias only.
fn particle_light(p: vec3f, center: vec3f, ds_dx: vec2f, ds_dy: vec2f) -> vec3f {
    let on_plane = particle_on_light_plane(p, center, receiver_to_light(view, center));
    let s = receiver_shadow_coord(view, on_plane);
    let visibility = shadow_visibility(s, ds_dx, ds_dy, vec2f(0.0), receiver_depth_bias(view));
    return receiver_in_cone(view, on_plane) * view.light_color.rgb * visibility;
}

@vertex
fn vs_particle(@builtin(vertex_index) vertex_index: u32, particle: ParticleInstance) -> ParticleVaryings {
    return particle_camera_vertex(vertex_index, particle);
}

@vertex
fn vs_particle_vertex_lit(@builtin(vertex_index) vertex_index: u32, particle: ParticleInstance) -> ParticleVaryings {
    var out = particle_camera_vertex(vertex_index, particle);
    // Derivatives for the jitter: a quarter of the particle across, in each basis direction.
    let center = particle.center_radius.xyz;
    let to_light = receiver_to_light(view, center);
    let basis = particle_basis(to_light);
    let node = mix(center, out.world_position, PARTICLE_GAUSS_NODE);
    let p = particle_on_light_plane(node, center, to_light);
    let s = receiver_shadow_coord(view, p);
    let step = 0.25 * particle.center_radius.w;
    let ds_dx = receiver_shadow_delta(view, p, s, basis[0] * step).xy;
    let ds_dy = receiver_shadow_delta(view, p, s, basis[1] * step).xy;
    out.vertex_light = particle_light(node, center, ds_dx, ds_dy);
    return out;
}

// Coverage of this fragment: particle alpha x texture x soft fade against the opaque scene.
fn particle_coverage(in: ParticleVaryings) -> f32 {
    let texture_coverage = textureSample(particle_texture, particle_sampler, in.uv).r;
    let scene = textureLoad(scene_depth, vec2i(floor(in.clip_position.xy)), 0).r;
    // Camera distances of the opaque surface behind and of this fragment, from their depths.
    let ndc = vec2f(2.0, -2.0) * in.clip_position.xy * view.viewport.zw + vec2f(-1.0, 1.0);
    let eye = view.camera_position.xyz;
    let fragment_distance = length(in.world_position - eye);
    let behind = receiver_world_from_ndc(view, vec3f(ndc, scene));
    let fade = particle_soft_fade(length(behind - eye), fragment_distance, particle_system.soft_fade);
    return clamp(in.translucency.a * texture_coverage * fade, 0.0, 1.0);
}

@fragment
fn fs_particle_reflect(in: ParticleVaryings) -> @location(0) vec4f {
    // Uniform control flow: derivatives and samples before anything varies.
    let center = in.center_radius.xyz;
    let on_plane = particle_on_light_plane(in.world_position, center, receiver_to_light(view, center));
    let s = receiver_shadow_coord(view, on_plane);
    let light = particle_light(in.world_position, center, dpdx(s.xy), dpdy(s.xy));
    let coverage = particle_coverage(in);
    return vec4f(particle_system.albedo * (view.ambient.rgb + light) * coverage, 1.0);
}

@fragment
fn fs_particle_reflect_vertex_lit(in: ParticleVaryings) -> @location(0) vec4f {
    let coverage = particle_coverage(in);
    return vec4f(particle_system.albedo * (view.ambient.rgb + in.vertex_light) * coverage, 1.0);
}

@fragment
fn fs_particle_transmit(in: ParticleVaryings) -> @location(0) vec4f {
    let coverage = particle_coverage(in);
    let t = clamp(in.translucency.rgb, vec3f(0.0), vec3f(1.0));
    return vec4f(vec3f(1.0 - coverage) + coverage * t, 1.0);
}
