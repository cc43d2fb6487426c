//! The receiver material: `StandardMaterial` extended with the coloured maps (one per cascade)
//! and the lookup's parameters (extension bindings from 100, Bevy's convention).

use bevy::pbr::{ExtendedMaterial, MaterialExtension};
use bevy::prelude::*;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::render::storage::ShaderBuffer;
use bevy::shader::ShaderRef;

use crate::{shaders, CssmSettings, CssmShadowMap};

/// A receiver of the kit's coloured shadows: Bevy's PBR material, its shadow-casting directional
/// light's term weighted by CSSM2's visibility (the plugin swaps one in for every lit
/// `StandardMaterial`; make your own with [`CssmReceiver::material`]).
pub type CssmMaterial = ExtendedMaterial<StandardMaterial, CssmReceiver>;

/// The lookup's parameters, as `receiver.wgsl`'s `CssmReceiverParams`.
#[derive(ShaderType, Reflect, Debug, Clone, Copy, PartialEq)]
pub struct CssmReceiverParams {
    pub depth_bias: f32,
    pub enabled: u32,
    pub pad0: u32,
    pub pad1: u32,
}

#[derive(Asset, AsBindGroup, Reflect, Debug, Clone)]
pub struct CssmReceiver {
    /// Cascade k's map (`CssmShadowMap::cascades`).
    #[texture(100)]
    pub cascade0: Handle<Image>,
    #[texture(101)]
    pub cascade1: Handle<Image>,
    #[texture(102)]
    pub cascade2: Handle<Image>,
    #[texture(103)]
    pub cascade3: Handle<Image>,
    #[uniform(104)]
    pub params: CssmReceiverParams,
    /// Spot light k's map (`CssmShadowMap::spots`).
    #[texture(105)]
    pub spot0: Handle<Image>,
    #[texture(106)]
    pub spot1: Handle<Image>,
    /// The per-frame light table (`CssmShadowMap::lights`).
    #[storage(107, read_only)]
    pub lights: Handle<ShaderBuffer>,
}

impl CssmReceiver {
    /// A receiver of `map` with the default settings (the plugin keeps its parameters equal to
    /// [`CssmSettings`]).
    pub fn new(map: &CssmShadowMap) -> Self {
        let [cascade0, cascade1, cascade2, cascade3] = map.cascades.clone();
        let [spot0, spot1] = map.spots.clone();
        Self {
            cascade0,
            cascade1,
            cascade2,
            cascade3,
            params: params(&CssmSettings::default()),
            spot0,
            spot1,
            lights: map.lights.clone(),
        }
    }

    /// `base` receiving the kit's coloured shadows from `map`.
    pub fn material(base: StandardMaterial, map: &CssmShadowMap) -> CssmMaterial {
        ExtendedMaterial {
            base,
            extension: Self::new(map),
        }
    }
}

impl MaterialExtension for CssmReceiver {
    fn fragment_shader() -> ShaderRef {
        ShaderRef::Handle(shaders::RECEIVER)
    }
}

fn params(settings: &CssmSettings) -> CssmReceiverParams {
    CssmReceiverParams {
        depth_bias: settings.depth_bias,
        enabled: settings.enabled as u32,
        pad0: 0,
        pad1: 0,
    }
}

/// Keeps every receiver's parameters equal to the settings, new receivers included (scheduled
/// before Bevy's asset events, so a change reaches the GPU in the frame it is made).
pub fn sync_receivers(settings: Res<CssmSettings>, mut materials: ResMut<Assets<CssmMaterial>>) {
    let wanted = params(&settings);
    let ids: Vec<_> = materials
        .iter()
        .filter(|(_, m)| m.extension.params != wanted)
        .map(|(id, _)| id)
        .collect();
    for id in ids {
        if let Some(mut m) = materials.get_mut(id) {
            m.extension.params = wanted;
        }
    }
}
