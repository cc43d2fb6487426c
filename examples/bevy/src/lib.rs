//! CSSM2 coloured shadows from Bevy's own glass: the CSSM WGSL kit (McGuire & Enderton 2011,
//! "Colored Stochastic Shadow Maps") inside Bevy 0.19.
//!
//! Add [`CssmPlugin`]; give each glass entity (a `Mesh3d` with a `StandardMaterial` or
//! [`CssmMaterial`], `AlphaMode::Blend`, its base colour the transmission and its alpha the
//! coverage) a [`CssmCaster`], which also makes it a [`NotShadowCaster`] so that Bevy's own
//! shadow pass stops casting it as opaque; give the receivers a [`CssmMaterial`]
//! (`ExtendedMaterial<StandardMaterial, CssmReceiver>`, built with [`CssmReceiver::new`]). The
//! plugin renders the glass into its own Rgba16Float map from the first cascade of the
//! directional light with shadow maps, for the 3D camera, each frame (one such light and one
//! active 3D camera); the receivers multiply that light's term (Bevy's shadow of the opaque
//! casters included) by the kit's coloured visibility.
//!
//! Every shader is composed from the kit's files by the `cssm-kit` crate, never copied.

mod caster_pass;
pub mod demo;
pub mod headless;
mod receiver;
pub mod scene_file;
mod shaders;

use bevy::asset::RenderAssetUsages;
use bevy::light::NotShadowCaster;
use bevy::pbr::MaterialPlugin;
use bevy::prelude::*;
use bevy::render::extract_resource::{ExtractResource, ExtractResourcePlugin};
use bevy::render::render_resource::{TextureFormat, TextureUsages};

pub use receiver::{CssmMaterial, CssmReceiver, CssmReceiverParams};

/// Marks a translucent caster. Its transmission and coverage come from its material's base
/// colour (linear RGB and alpha) unless `transmission` overrides them. Requires
/// [`NotShadowCaster`]: Bevy's shadow pass would otherwise cast the glass as opaque.
#[derive(Component, Clone, Copy, Debug, Default)]
#[require(NotShadowCaster)]
pub struct CssmCaster {
    /// rgb: transmission, a: coverage; `None` reads the material's base colour.
    pub transmission: Option<LinearRgba>,
}

/// Bevy glass as the plugin reads it: `colour` is the linear transmission (rgb) and coverage
/// (alpha), blended, both faces drawn, matte.
pub fn glass(colour: LinearRgba) -> StandardMaterial {
    StandardMaterial {
        base_color: colour.into(),
        alpha_mode: AlphaMode::Blend,
        double_sided: true,
        cull_mode: None,
        perceptual_roughness: 1.0,
        reflectance: 0.0,
        ..default()
    }
}

/// The plugin's settings (a resource; change it at any time).
#[derive(Resource, Clone, Debug, ExtractResource)]
pub struct CssmSettings {
    /// The kit's shadows on (`false`: Bevy's lighting unchanged, the map still drawn).
    pub enabled: bool,
    /// The stochastic test's seed: change it each frame when a history or TAA accumulates.
    pub seed: u32,
    /// One xi for the three channels (the kit's default: noise in brightness, not in hue).
    pub one_for_all: bool,
    /// The constant light-depth bias of the lookup (shadow_space.wgsl): two Rgba16Float steps
    /// near the far plane, 2^-10, for cascade 0's depth range.
    pub depth_bias: f32,
}

impl Default for CssmSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            seed: 0,
            one_for_all: true,
            depth_bias: 1.0 / 1024.0,
        }
    }
}

/// The coloured shadow map the plugin draws (Rgba16Float, `size` squared): the handle a
/// [`CssmReceiver`] binds.
#[derive(Resource, Clone, Debug, ExtractResource)]
pub struct CssmShadowMap {
    pub image: Handle<Image>,
    pub size: u32,
}

/// Adds the translucent caster pass, the receiver material and the settings.
pub struct CssmPlugin {
    /// Side of the coloured map in texels (Bevy's `DirectionalLightShadowMap` is 2048 by
    /// default; the kit's 13 taps reach 7 texels).
    pub map_size: u32,
}

impl Default for CssmPlugin {
    fn default() -> Self {
        Self { map_size: 1024 }
    }
}

impl Plugin for CssmPlugin {
    fn build(&self, app: &mut App) {
        shaders::register(app);
        let mut map = Image::new_target_texture(
            self.map_size,
            self.map_size,
            TextureFormat::Rgba16Float,
            None,
        );
        map.asset_usage = RenderAssetUsages::RENDER_WORLD;
        map.texture_descriptor.usage =
            TextureUsages::RENDER_ATTACHMENT | TextureUsages::TEXTURE_BINDING;
        let image = app.world_mut().resource_mut::<Assets<Image>>().add(map);
        app.insert_resource(CssmShadowMap {
            image,
            size: self.map_size,
        })
        .init_resource::<CssmSettings>()
        .add_plugins((
            MaterialPlugin::<CssmMaterial>::default(),
            ExtractResourcePlugin::<CssmSettings>::default(),
            ExtractResourcePlugin::<CssmShadowMap>::default(),
        ))
        .add_systems(
            PostUpdate,
            receiver::sync_receivers.before(bevy::asset::AssetEventSystems),
        );
        caster_pass::build(app);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_plugin_carries_the_kits_version() {
        assert_eq!(
            env!("CARGO_PKG_VERSION"),
            cssm_kit::version(),
            "bump examples/bevy/Cargo.toml with wgsl/VERSION"
        );
    }
}
