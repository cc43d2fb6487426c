//! The plugin's work on the main world, so that a scene as it loads (a glTF's `WorldAssetRoot`,
//! or meshes spawned by code) needs nothing per entity:
//!
//! - every lit `MeshMaterial3d<StandardMaterial>` becomes a receiver: the plugin swaps in a
//!   [`CssmMaterial`] made from it (one per source material, kept equal to it when it changes),
//!   and records the source in [`CssmSource`]. Bevy's PBR shader has no hook through which a
//!   plugin could colour a light's term in place (`fetch_directional_shadow` returns one f32 and
//!   its functions are not `virtual` for naga_oil overrides), so the type changes; docs/engines.md
//!   weighs the options;
//! - every mesh whose material the mapping ([`crate::classify`]) sends to the kit gets a
//!   [`CssmKitCaster`] with its t and coverage and a `NotShadowCaster` (else Bevy's pass casts it
//!   black), reclassified when its material changes.

use std::collections::HashMap;

use bevy::light::NotShadowCaster;
use bevy::prelude::*;

use crate::classify::{classify, CasterClass};
use crate::{
    CssmCaster, CssmMaterial, CssmReceiver, CssmShadowMap, NotCssmCaster, NotCssmReceiver,
};

/// The `StandardMaterial` an entity's [`CssmMaterial`] was made from by the plugin (read it, or
/// change that asset: the receiver follows).
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component)]
pub struct CssmSource(pub Handle<StandardMaterial>);

/// A translucent caster as the plugin classified it (set by the plugin; read it to see what the
/// caster pass draws): t (linear RGB) and coverage at the material's factors.
#[derive(Component, Clone, Copy, Debug, Reflect)]
#[reflect(Component)]
pub struct CssmKitCaster {
    pub t: Vec3,
    pub alpha: f32,
    /// The plugin added the entity's `NotShadowCaster` (and takes it away with this).
    pub(crate) added_not_shadow_caster: bool,
}

/// One receiver per source material.
#[derive(Resource, Default)]
pub(crate) struct Receivers {
    by_source: HashMap<AssetId<StandardMaterial>, Handle<CssmMaterial>>,
}

/// Swaps each lit `StandardMaterial` for its receiver. Entities whose material has not loaded
/// yet keep theirs until it has (the query holds only entities not swapped yet).
pub(crate) fn make_receivers(
    mut commands: Commands,
    query: Query<(Entity, &MeshMaterial3d<StandardMaterial>), Without<NotCssmReceiver>>,
    standard: Res<Assets<StandardMaterial>>,
    mut materials: ResMut<Assets<CssmMaterial>>,
    map: Res<CssmShadowMap>,
    mut receivers: ResMut<Receivers>,
) {
    for (entity, source) in &query {
        let receiver = match receivers.by_source.get(&source.id()) {
            Some(r) => r.clone(),
            None => {
                let Some(base) = standard.get(&source.0) else {
                    continue;
                };
                // Unlit surfaces receive no light, so no shadow: they keep their material.
                if base.unlit {
                    commands.entity(entity).insert(NotCssmReceiver);
                    continue;
                }
                let r = materials.add(CssmReceiver::material(base.clone(), &map));
                receivers.by_source.insert(source.id(), r.clone());
                r
            }
        };
        commands
            .entity(entity)
            .remove::<MeshMaterial3d<StandardMaterial>>()
            .insert((MeshMaterial3d(receiver), CssmSource(source.0.clone())));
    }
}

/// Keeps each receiver's base equal to its source, and forgets receivers whose source is gone.
pub(crate) fn sync_receivers_to_sources(
    mut events: MessageReader<AssetEvent<StandardMaterial>>,
    standard: Res<Assets<StandardMaterial>>,
    mut materials: ResMut<Assets<CssmMaterial>>,
    mut receivers: ResMut<Receivers>,
) {
    for event in events.read() {
        match event {
            AssetEvent::Modified { id } => {
                let (Some(handle), Some(source)) = (receivers.by_source.get(id), standard.get(*id))
                else {
                    continue;
                };
                if let Some(mut receiver) = materials.get_mut(handle) {
                    receiver.base = source.clone();
                }
            }
            AssetEvent::Removed { id } | AssetEvent::Unused { id } => {
                receivers.by_source.remove(id);
            }
            _ => {}
        }
    }
}

/// The material an entity casts by: its source, its own StandardMaterial or its receiver's base.
type CasterQuery = (
    Entity,
    Option<&'static CssmSource>,
    Option<&'static MeshMaterial3d<StandardMaterial>>,
    Option<&'static MeshMaterial3d<CssmMaterial>>,
    Option<&'static CssmCaster>,
    Option<&'static CssmKitCaster>,
    Has<NotShadowCaster>,
);

/// Classifies meshes whose material changed (or every mesh, on a frame where a material asset
/// changed or loaded) and marks the kit's casters.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub(crate) fn mark_casters(
    mut commands: Commands,
    mut events: MessageReader<AssetEvent<StandardMaterial>>,
    all: Query<CasterQuery, (With<Mesh3d>, Without<NotCssmCaster>)>,
    changed: Query<
        CasterQuery,
        (
            With<Mesh3d>,
            Without<NotCssmCaster>,
            Or<(
                Changed<CssmSource>,
                Changed<MeshMaterial3d<StandardMaterial>>,
                Changed<MeshMaterial3d<CssmMaterial>>,
                Changed<CssmCaster>,
            )>,
        ),
    >,
    opted_out: Query<(Entity, &CssmKitCaster), With<NotCssmCaster>>,
    mut opted_in: RemovedComponents<NotCssmCaster>,
    mut unforced: RemovedComponents<CssmCaster>,
    standard: Res<Assets<StandardMaterial>>,
    extended: Res<Assets<CssmMaterial>>,
) {
    let any_asset_changed = events.read().any(|e| {
        matches!(
            e,
            AssetEvent::Added { .. }
                | AssetEvent::Modified { .. }
                | AssetEvent::LoadedWithDependencies { .. }
        )
    });
    let mut entities: Vec<Entity> = if any_asset_changed {
        all.iter().map(|q| q.0).collect()
    } else {
        changed.iter().map(|q| q.0).collect()
    };
    // An opt-out or an override taken away: the entity is classified again.
    entities.extend(opted_in.read());
    entities.extend(unforced.read());
    for entity in entities {
        let Ok((entity, source, own, receiver, forced, marked, not_shadow)) = all.get(entity)
        else {
            continue;
        };
        let material = source
            .and_then(|s| standard.get(&s.0))
            .or_else(|| own.and_then(|m| standard.get(&m.0)))
            .or_else(|| receiver.and_then(|m| extended.get(&m.0)).map(|m| &m.base));
        let Some(material) = material else {
            continue;
        };
        let (_, class) = classify(material, forced.map(|c| c.transmission));
        let mut entity = commands.entity(entity);
        match class {
            CasterClass::Bevy => {
                if let Some(m) = marked {
                    entity.remove::<CssmKitCaster>();
                    if m.added_not_shadow_caster {
                        entity.remove::<NotShadowCaster>();
                    }
                }
            }
            CasterClass::None | CasterClass::Kit { .. } => {
                let (t, alpha) = match class {
                    CasterClass::Kit { t, alpha } => (t, alpha),
                    _ => (Vec3::ONE, 0.0),
                };
                // Unchanged (another material's event): left alone, so that nothing downstream
                // sees it changed (the render world queues a changed caster again everywhere).
                if marked.is_some_and(|m| m.t == t && m.alpha == alpha) && not_shadow {
                    continue;
                }
                let added = marked.map_or(!not_shadow, |m| m.added_not_shadow_caster);
                entity.insert(CssmKitCaster {
                    t,
                    alpha,
                    added_not_shadow_caster: added,
                });
                if !not_shadow {
                    entity.insert(NotShadowCaster);
                }
            }
        }
    }
    // An opt-out added later: the entity goes back to Bevy's shadow pass.
    for (entity, marked) in &opted_out {
        let mut entity = commands.entity(entity);
        entity.remove::<CssmKitCaster>();
        if marked.added_not_shadow_caster {
            entity.remove::<NotShadowCaster>();
        }
    }
}
