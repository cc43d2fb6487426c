//! The kit's casters go through Bevy's own mesh path (cssm-bevy's `CssmCasterPhase` on Bevy's
//! shadow views): a skinned glass pane's shadow is where its joint puts it, and moves when the
//! joint moves (the pane's own transform stays at the origin: a pass that drew the mesh at its
//! transform would cast onto nothing here); a pane outside every camera's view still casts into
//! the view (Bevy's visibility never marks a `NotShadowCaster` visible for a light: the plugin
//! does); and that pane opted out at run time (`NotCssmCaster`) goes back to Bevy's own pass
//! (black), and opted in again casts its colour again (Bevy's `Shadow` phase and the kit's both
//! take a switched entity out of their bins). Colours as in the glTF tests: the kit-on over kit-off ratio over seeds against the
//! pane's transmittance 1 - alpha (1 - t) (the paper's eq. 1), 1 on open floor, within 5
//! standard errors plus 0.03 (`common::off_reference`).

use crate::common::{off_reference, patch, pixels, point, ratios, SETTLE};
use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::DynamicSkinnedMeshBounds;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use cssm_bevy_demo::demo::{on_floor, spawn_stage, Pane};
use cssm_bevy_demo::headless::DemoApp;

const WIDTH: u32 = 256;
const HEIGHT: u32 = 192;

/// The skinned pane: its joint first at `FIRST`, then at `SECOND`.
const SKINNED: Pane = Pane {
    centre: Vec3::new(-1.5, 1.2, -0.5),
    size: 1.4,
    colour: LinearRgba::new(0.9, 0.3, 0.2, 0.85),
};
const FIRST: Vec3 = SKINNED.centre;
const SECOND: Vec3 = Vec3::new(1.5, 1.2, -0.5);
/// A pane above and behind the camera (54 degrees above its view axis, Bevy's vertical field of
/// view being 45), whose shadow falls at (-1, 0, 1.5), in view.
const UNSEEN: Pane = Pane {
    centre: Vec3::new(2.5, 7.0, -0.6),
    size: 1.0,
    colour: LinearRgba::new(0.2, 0.5, 0.9, 0.8),
};

#[derive(Component)]
struct Joint;

#[derive(Component)]
struct Unseen;

/// A horizontal square `size` wide, every vertex bound to joint 0 with weight 1 (bind pose:
/// centred on the joint).
fn skinned_square(size: f32) -> Mesh {
    let h = 0.5 * size;
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_POSITION,
        vec![[-h, 0.0, -h], [h, 0.0, -h], [h, 0.0, h], [-h, 0.0, h]],
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, vec![[0.0, 1.0, 0.0]; 4])
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_UV_0,
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(vec![[0, 0, 0, 0]; 4]),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT, vec![[1.0, 0.0, 0.0, 0.0]; 4])
    .with_inserted_indices(Indices::U16(vec![0, 2, 1, 0, 3, 2]))
    .with_generated_skinned_mesh_bounds()
    .expect("the square has positions and joints")
}

fn scene(world: &mut World, target: Handle<Image>) {
    let bindposes = world
        .resource_mut::<Assets<SkinnedMeshInverseBindposes>>()
        .add(vec![Mat4::IDENTITY]);
    let skinned = world
        .resource_mut::<Assets<Mesh>>()
        .add(skinned_square(SKINNED.size));
    world.resource_scope(|world, mut meshes: Mut<Assets<Mesh>>| {
        world.resource_scope(|world, mut materials: Mut<Assets<StandardMaterial>>| {
            let mut commands = world.commands();
            spawn_stage(&mut commands, &mut meshes, &mut materials, Some(target));
            let joint = commands
                .spawn((Joint, Transform::from_translation(FIRST)))
                .id();
            commands.spawn((
                Mesh3d(skinned),
                MeshMaterial3d(materials.add(cssm_bevy::glass(SKINNED.colour))),
                SkinnedMesh {
                    inverse_bindposes: bindposes,
                    joints: vec![joint],
                },
                DynamicSkinnedMeshBounds,
            ));
            commands.spawn((
                Mesh3d(meshes.add(Plane3d::default().mesh().size(UNSEEN.size, UNSEEN.size))),
                MeshMaterial3d(materials.add(cssm_bevy::glass(UNSEEN.colour))),
                Transform::from_translation(UNSEEN.centre),
                Unseen,
            ));
        });
    });
}

#[test]
fn a_skinned_pane_casts_where_its_joint_is_and_an_unseen_pane_still_casts() {
    let _app = crate::common::one_app_at_a_time();
    let mut demo = DemoApp::with_world(WIDTH, HEIGHT, 1024, None, scene);
    eprintln!("adapter: {}", demo.adapter());
    let points = [
        point(
            "under the joint's first place",
            on_floor(FIRST).x,
            on_floor(FIRST).z,
            3,
        ),
        point(
            "under the joint's second place",
            on_floor(SECOND).x,
            on_floor(SECOND).z,
            3,
        ),
        point(
            "under the pane outside the view",
            on_floor(UNSEEN.centre).x,
            on_floor(UNSEEN.centre).z,
            3,
        ),
        point("open floor", -2.0, 2.2, 3),
    ];
    let at = pixels(&mut demo, &points);
    let skinned = SKINNED.transmittance();
    let unseen = UNSEEN.transmittance();
    eprintln!("the joint at its first place:");
    let (first, kit) = ratios(&mut demo, &points, &at);
    let open = patch(&kit, at[3], 3);
    assert!(open.min_element() > 0.1, "the open floor is lit: {open}");
    let mut failures = off_reference(&points, &first, &[skinned, Vec3::ONE, unseen, Vec3::ONE]);
    {
        let world = demo.app.world_mut();
        let mut joints = world.query_filtered::<&mut Transform, With<Joint>>();
        joints.single_mut(world).expect("one joint").translation = SECOND;
    }
    eprintln!("the joint moved:");
    let (second, _) = ratios(&mut demo, &points, &at);
    failures.extend(off_reference(
        &points,
        &second,
        &[Vec3::ONE, skinned, unseen, Vec3::ONE],
    ));

    // Opted out: Bevy's shadow pass casts it, opaque.
    let unseen_pane = {
        let world = demo.app.world_mut();
        let mut q = world.query_filtered::<Entity, With<Unseen>>();
        q.single(world).expect("one unseen pane")
    };
    demo.app
        .world_mut()
        .entity_mut(unseen_pane)
        .insert(cssm_bevy::NotCssmCaster);
    let opted_out = demo.frame(SETTLE);
    let open = patch(&opted_out, at[3], 3);
    let under = patch(&opted_out, at[2], 3);
    eprintln!("opted out: under the pane {under:.3}, open floor {open:.3}");
    if under.max_element() > 0.02 * open.min_element() {
        failures.push("opted out: the pane casts Bevy's black shadow");
    }
    // Opted in again: the kit's colour, and no black from Bevy's pass.
    demo.app
        .world_mut()
        .entity_mut(unseen_pane)
        .remove::<cssm_bevy::NotCssmCaster>();
    eprintln!("opted in again:");
    let (again, _) = ratios(&mut demo, &points, &at);
    failures.extend(off_reference(
        &points[2..],
        &again[2..],
        &[unseen, Vec3::ONE],
    ));
    assert!(
        failures.is_empty(),
        "regions off their expected colour: {failures:?}"
    );
}
