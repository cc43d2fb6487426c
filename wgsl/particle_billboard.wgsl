// SPDX-License-Identifier: MIT OR Apache-2.0
// particle_billboard.wgsl: library. Billboard particles shared by the shadow passes (light-facing
// quads) and the camera pass (camera-facing): the instance stream, the particle system's uniform,
// the quad's corners and the sphere each particle stands for.
// Paper: McGuire & Enderton 2011, sec. 4.1 and Figure 6 (particle smoke of texture-mapped
//   billboards casting and receiving coloured shadows; "banding artifacts ... occur because the
//   particles are billboards. The soft particle method ... can be used to conceal this artifact").
// requires: none
// conventions: one instance per particle (instance step mode), PARTICLE_VERTEX_COUNT (6) vertices
//   each (two triangles, no index buffer): center_radius = (world centre, radius = the quad's half
//   size in world units), translucency = (t r, g, b, alpha), eq. 1's inputs. Corner c in [-1, 1]^2
//   maps to uv = 0.5 c * (1, -1) + 0.5. Each particle stands for a sphere of its radius: its
//   coverage texture is the sphere's projected density, its depth extent along the light at c
//   +-radius sqrt(1 - |c|^2).

struct ParticleInstance {
    @location(0) center_radius: vec4f,
    @location(1) translucency: vec4f,
}

struct ParticleSystem {
    // Diffuse albedo of the particles (camera pass).
    albedo: vec3f,
    // 0: every billboard writes one planar depth (the paper). 1: each shadow-map fragment takes a
    // random depth inside the particle's sphere (caster_particles.wgsl), against depth slicing.
    depth_spread: f32,
    // Soft-particle fade distance in world units (camera pass); 0 turns the fade off.
    soft_fade: f32,
}

const PARTICLE_VERTEX_COUNT: u32 = 6u;

fn particle_corner(vertex_index: u32) -> vec2f {
    const corners = array<vec2f, 6>(
        vec2f(-1.0, -1.0), vec2f(1.0, -1.0), vec2f(1.0, 1.0),
        vec2f(-1.0, -1.0), vec2f(1.0, 1.0), vec2f(-1.0, 1.0),
    );
    return corners[vertex_index % PARTICLE_VERTEX_COUNT];
}

// Right and up unit vectors of a quad whose normal is `facing` (unit): the quad faces that way.
fn particle_basis(facing: vec3f) -> mat2x3f {
    var hint = vec3f(0.0, 1.0, 0.0);
    if (abs(facing.y) > 0.99) {
        hint = vec3f(0.0, 0.0, 1.0);
    }
    let right = normalize(cross(hint, facing));
    return mat2x3f(right, cross(facing, right));
}

// Half the sphere's thickness along the quad's normal at corner coordinate c, in radii.
fn particle_half_thickness(corner: vec2f) -> f32 {
    return sqrt(max(1.0 - dot(corner, corner), 0.0));
}

// p moved along the light direction onto the plane through the particle's centre that faces the
// light: the point of the light-facing billboard (the one in the shadow map) that p's light ray
// crosses. A particle looked up there is at its own depth in the map, so it never shadows itself.
fn particle_on_light_plane(p: vec3f, center: vec3f, to_light: vec3f) -> vec3f {
    return p - dot(p - center, to_light) * to_light;
}

// Soft particles: fade to zero where the particle's quad nears the opaque surface behind it, so a
// billboard cutting through geometry shows no hard line. Distances are from the camera.
fn particle_soft_fade(scene_distance: f32, particle_distance: f32, fade_distance: f32) -> f32 {
    if (fade_distance <= 0.0) {
        return 1.0;
    }
    return clamp((scene_distance - particle_distance) / fade_distance, 0.0, 1.0);
}
