//! The demo scene: two coloured glass panes (Bevy `StandardMaterial`s, `AlphaMode::Blend`)
//! stacked over a white floor beside an opaque box, one directional light. The geometry is
//! public so that the test computes the expected colours from it.

use bevy::camera::Hdr;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::light::GlobalAmbientLight;
use bevy::prelude::*;
use bevy::render::view::Msaa;

/// A horizontal glass pane: a square `size` wide centred at `centre`.
#[derive(Clone, Copy, Debug)]
pub struct Pane {
    pub centre: Vec3,
    pub size: f32,
    /// Linear RGB transmission and the coverage (Bevy's base colour and alpha).
    pub colour: LinearRgba,
}

impl Pane {
    /// The fraction of each channel that crosses the pane: 1 - alpha (1 - t) (the paper's eq. 1).
    pub fn transmittance(&self) -> Vec3 {
        let t = Vec3::new(self.colour.red, self.colour.green, self.colour.blue);
        Vec3::ONE - self.colour.alpha * (Vec3::ONE - t)
    }
}

/// The scene's facts.
pub const RED: Pane = Pane {
    centre: Vec3::new(-0.5, 1.4, 0.0),
    size: 1.4,
    colour: LinearRgba::new(0.9, 0.25, 0.2, 0.9),
};
pub const BLUE: Pane = Pane {
    centre: Vec3::new(0.0, 0.8, 0.1),
    size: 1.4,
    colour: LinearRgba::new(0.2, 0.45, 0.9, 0.9),
};
/// The opaque box: centre and size.
pub const BOX_CENTRE: Vec3 = Vec3::new(1.8, 0.5, -1.0);
pub const BOX_SIZE: Vec3 = Vec3::new(0.5, 1.0, 0.5);
/// Towards the light (not normalised).
pub const TO_LIGHT: Vec3 = Vec3::new(0.5, 1.0, -0.3);
pub const CAMERA: Vec3 = Vec3::new(0.0, 4.5, 6.0);
pub const LOOK_AT: Vec3 = Vec3::new(0.0, 0.4, 0.0);

/// Where the light's ray through `p` meets the floor (y = 0).
pub fn on_floor(p: Vec3) -> Vec3 {
    let d = TO_LIGHT.normalize();
    p - d * (p.y / d.y)
}

/// Spawns the scene; the camera renders into `target` (None: the primary window).
pub fn spawn(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    target: Option<Handle<Image>>,
) {
    spawn_stage(commands, meshes, materials, target);
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::from_size(BOX_SIZE))),
        MeshMaterial3d(materials.add(matte(Color::srgb(0.8, 0.8, 0.8)))),
        Transform::from_translation(BOX_CENTRE),
    ));
    for pane in [RED, BLUE] {
        // Bevy's glass: its colour is the transmission, its alpha the coverage (the mapping's
        // `blend` row). Nothing per entity: the plugin finds it a caster (and a
        // NotShadowCaster, so Bevy's shadow pass no longer casts it as opaque) and a receiver
        // (its lit face must stay lit).
        commands.spawn((
            Mesh3d(meshes.add(Plane3d::default().mesh().size(pane.size, pane.size))),
            MeshMaterial3d(materials.add(cssm_bevy::glass(pane.colour))),
            Transform::from_translation(pane.centre),
        ));
    }
}

/// A matte surface of colour `c`.
pub fn matte(c: Color) -> StandardMaterial {
    StandardMaterial {
        base_color: c,
        perceptual_roughness: 1.0,
        reflectance: 0.0,
        ..default()
    }
}

/// The demo's stage without its casters: no ambient light, the 8 m floor, the light (towards
/// [`TO_LIGHT`]) and the camera (at [`CAMERA`], rendering into `target`; None: the primary
/// window).
pub fn spawn_stage(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    target: Option<Handle<Image>>,
) {
    commands.insert_resource(GlobalAmbientLight {
        brightness: 0.0,
        ..default()
    });
    // The floor has a clearcoat and an anisotropic base layer, so that the receiver's shader
    // variants for those layers compile and run in the test (on this rough floor they change
    // the ratios by under 0.01, inside the test's bound).
    let floor = StandardMaterial {
        clearcoat: 0.3,
        clearcoat_perceptual_roughness: 0.4,
        anisotropy_strength: 0.5,
        ..matte(Color::WHITE)
    };
    commands.spawn((
        Mesh3d(
            meshes.add(
                Plane3d::default()
                    .mesh()
                    .size(8.0, 8.0)
                    .build()
                    .with_generated_tangents()
                    .expect("a plane has UVs"),
            ),
        ),
        MeshMaterial3d(materials.add(floor)),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 4000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_translation(TO_LIGHT).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let mut camera = commands.spawn((
        Camera3d::default(),
        Camera {
            clear_color: ClearColorConfig::Custom(Color::BLACK),
            ..default()
        },
        Hdr,
        Tonemapping::None,
        Msaa::Off,
        Transform::from_translation(CAMERA).looking_at(LOOK_AT, Vec3::Y),
    ));
    if let Some(target) = target {
        camera.insert(RenderTarget::Image(target.into()));
    }
}

/// The instanced field: `side` x `side` glass squares, one mesh and one material (Bevy batches
/// them as instances), [`FIELD_PANE`] wide at a pitch of [`FIELD_PITCH`], centred over the
/// floor at [`FIELD_HEIGHT`]: above the camera, so that none is in its view (each one's shadow is
/// the kit's only through the light's views).
pub const FIELD_PITCH: f32 = 0.5;
pub const FIELD_PANE: Pane = Pane {
    centre: Vec3::new(0.0, FIELD_HEIGHT, 0.0),
    size: 0.3,
    colour: LinearRgba::new(0.3, 0.8, 0.4, 0.8),
};
pub const FIELD_HEIGHT: f32 = 6.0;

/// The centre of the field's square (i, j), 0 <= i, j < side.
pub fn field_centre(side: u32, i: u32, j: u32) -> Vec3 {
    let offset = 0.5 * (side as f32 - 1.0) * FIELD_PITCH;
    Vec3::new(
        i as f32 * FIELD_PITCH - offset,
        FIELD_HEIGHT,
        j as f32 * FIELD_PITCH - offset,
    )
}

/// Spawns the field (see [`FIELD_PITCH`]).
pub fn spawn_field(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    side: u32,
) {
    let mesh = meshes.add(
        Plane3d::default()
            .mesh()
            .size(FIELD_PANE.size, FIELD_PANE.size),
    );
    let material = materials.add(cssm_bevy::glass(FIELD_PANE.colour));
    let panes: Vec<_> = (0..side * side)
        .map(|k| {
            (
                Mesh3d(mesh.clone()),
                MeshMaterial3d(material.clone()),
                Transform::from_translation(field_centre(side, k % side, k / side)),
            )
        })
        .collect();
    commands.spawn_batch(panes);
}
