// SPDX-License-Identifier: MIT OR Apache-2.0
// particle_bindings.wgsl: bindings. The particle system's resources, shared by its shadow passes
// (caster_particles.wgsl) and its camera pass (particle_camera.wgsl).
// Paper: McGuire & Enderton 2011, Figure 6 (texture-mapped billboards).
// requires: particle_billboard.wgsl
// conventions: see particle_billboard.wgsl. particle_texture: coverage in .r (a soft disc when the
//   system has no texture); particle_sampler filters and clamps to the edge.

@group(2) @binding(0) var<uniform> particle_system: ParticleSystem;
@group(2) @binding(1) var particle_texture: texture_2d<f32>;
@group(2) @binding(2) var particle_sampler: sampler;
