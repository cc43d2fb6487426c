//! CSSM2 coloured shadows from Bevy's own glass: the CSSM WGSL kit (McGuire & Enderton 2011,
//! "Colored Stochastic Shadow Maps") inside Bevy 0.19.
//!
//! Add [`CssmPlugin`] and nothing else: the plugin finds the translucent casters from their
//! `StandardMaterial`s as they load (glTF scenes included; the mapping is [`classify::RULES`]),
//! makes them `NotShadowCaster`s so that Bevy's shadow pass stops casting them black, draws them
//! into one Rgba16Float map per cascade of the shadow-casting directional light (Bevy's own
//! cascades, for the first active 3D camera) and per shadow-casting spot light (two at most),
//! and makes every lit `StandardMaterial` a receiver
//! ([`CssmMaterial`], swapped in with the source kept in [`CssmSource`]) whose directional term
//! is weighted by the kit's coloured visibility, with Bevy's cascade selection and blending.
//! Opt out per entity with [`NotCssmCaster`] and [`NotCssmReceiver`]; force a caster's colour
//! with [`CssmCaster`].
//!
//! Every shader is composed from the kit's files by the `cssm-kit` crate, never copied.

mod auto;
mod caster_draw;
mod caster_pass;
mod caster_phase;
pub mod classify;
mod light_views;
mod receiver;
mod shaders;
mod spot;

use bevy::asset::RenderAssetUsages;
use bevy::pbr::MaterialPlugin;
use bevy::prelude::*;
use bevy::render::extract_resource::{ExtractResource, ExtractResourcePlugin};
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::renderer::RenderDevice;
use bevy::render::storage::ShaderBuffer;
use bevy::render::RenderApp;

pub use auto::{CssmKitCaster, CssmSource};
pub use caster_phase::{CasterBatchSetKey, CasterBinKey, CssmCasterPhase};
pub use light_views::CssmSpotFit;
pub use receiver::{CssmMaterial, CssmReceiver, CssmReceiverParams};
pub use spot::MAX_SPOTS;

/// The version of the WGSL kit the plugin's shaders are composed from (the crate's own version
/// is the same).
pub fn kit_version() -> &'static str {
    cssm_kit::version()
}

/// The most cascades the kit draws for a light: Bevy's `MAX_CASCADES_PER_LIGHT` on native
/// targets (bevy_pbr 0.19.1 src/render/light.rs:228; WebGL2 has 1).
pub const MAX_CASCADES: usize = 4;

/// Forces an entity to be a translucent caster of the kit (the plugin finds glass by itself:
/// this is the override). `transmission` sets t (rgb) and coverage (a); `None` keeps the
/// mapping's, or the base colour and its alpha where the mapping leaves the material to Bevy's
/// pass. The plugin gives it a `NotShadowCaster` (Bevy's shadow pass would otherwise cast it as
/// opaque) and takes that away with the `CssmCaster`.
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component)]
pub struct CssmCaster {
    /// rgb: transmission, a: coverage; `None` reads the material's base colour.
    pub transmission: Option<LinearRgba>,
}

/// Leaves an entity to Bevy's own shadow pass (the kit does not cast it, whatever its material).
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component)]
pub struct NotCssmCaster;

/// Keeps an entity's `StandardMaterial` as it is (it receives Bevy's shadows only).
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component)]
pub struct NotCssmReceiver;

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
#[derive(Resource, Clone, Debug, ExtractResource, Reflect)]
#[reflect(Resource)]
pub struct CssmSettings {
    /// The kit's shadows on (`false`: Bevy's lighting unchanged, the map still drawn).
    pub enabled: bool,
    /// The stochastic test's seed (the first frame's, when it advances).
    pub seed: u32,
    /// When the seed advances by one each frame, so that a history averages the noise away.
    pub seed_per_frame: SeedPerFrame,
    /// One xi for the three channels (the kit's default: noise in brightness, not in hue).
    pub one_for_all: bool,
    /// The constant light-depth bias of the lookup (shadow_space.wgsl), in each cascade's own
    /// [0, 1] depth: two Rgba16Float steps near the far plane, 2^-10 (the map's precision, so
    /// the same for every cascade).
    pub depth_bias: f32,
}

impl Default for CssmSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            seed: 0,
            seed_per_frame: SeedPerFrame::WithTemporalJitter,
            one_for_all: true,
            depth_bias: 1.0 / 1024.0,
        }
    }
}

/// When [`CssmSettings::seed`] advances by itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
pub enum SeedPerFrame {
    /// When the camera the maps are drawn for has Bevy's `TemporalJitter` (added by
    /// `TemporalAntiAliasing`): TAA's history then averages the stochastic noise over frames.
    /// Without a history a fixed seed keeps the noise still rather than flickering.
    #[default]
    WithTemporalJitter,
    /// Every frame (your own history, e.g. the kit's `temporal_visibility.wgsl`).
    Always,
    /// Never: the seed is yours to set.
    Never,
}

/// The coloured shadow maps the plugin draws, one per cascade of the directional light and one
/// per spot light (Rgba16Float, `size` squared), and the receivers' per-frame light table: the
/// handles a [`CssmReceiver`] binds.
#[derive(Resource, Clone, Debug, ExtractResource)]
pub struct CssmShadowMap {
    pub cascades: [Handle<Image>; MAX_CASCADES],
    pub spots: [Handle<Image>; MAX_SPOTS],
    /// Each spot's projection and Bevy's index for it, written by the render world each frame.
    pub lights: Handle<ShaderBuffer>,
    pub size: u32,
}

/// Adds the translucent caster pass, the receiver material and the settings.
pub struct CssmPlugin {
    /// Side of each cascade's coloured map in texels (Bevy's `DirectionalLightShadowMap` is
    /// 2048 by default; the kit's 13 taps reach 7 texels).
    pub map_size: u32,
    /// Swap every lit `StandardMaterial` for a receiver (`false`: only the [`CssmMaterial`]s
    /// you make receive the coloured shadows).
    pub auto_receivers: bool,
}

impl Default for CssmPlugin {
    fn default() -> Self {
        Self {
            map_size: 1024,
            auto_receivers: true,
        }
    }
}

impl Plugin for CssmPlugin {
    fn build(&self, app: &mut App) {
        shaders::register(app);
        app.init_resource::<CssmSettings>()
            .init_resource::<auto::Receivers>()
            .register_type::<CssmSettings>()
            .register_type::<CssmCaster>()
            .register_type::<CssmKitCaster>()
            .register_type::<CssmSource>()
            .register_type::<NotCssmCaster>()
            .register_type::<NotCssmReceiver>()
            .register_type::<CssmSpotFit>()
            .register_required_components::<bevy::light::SpotLight, CssmSpotFit>()
            .add_plugins((
                MaterialPlugin::<CssmMaterial>::default(),
                ExtractResourcePlugin::<CssmSettings>::default(),
                ExtractResourcePlugin::<CssmShadowMap>::default(),
            ))
            .add_systems(
                PostUpdate,
                (auto::sync_receivers_to_sources, receiver::sync_receivers)
                    .chain()
                    .before(bevy::asset::AssetEventSystems),
            )
            .add_systems(PostUpdate, auto::mark_casters)
            .add_systems(
                PostUpdate,
                light_views::add_casters_to_light_views
                    .after(bevy::light::SimulationLightSystems::CheckLightVisibility)
                    .before(bevy::camera::visibility::VisibilitySystems::MarkNewlyHiddenEntitiesInvisible),
            );
        if self.auto_receivers {
            app.add_systems(PostUpdate, auto::make_receivers);
        }
        caster_pass::build(app);
    }

    /// The maps are made here, once the render device (and its limits) exists.
    fn finish(&self, app: &mut App) {
        let limit = app
            .get_sub_app(RenderApp)
            .and_then(|r| r.world().get_resource::<RenderDevice>())
            .map(|d| d.limits().max_texture_dimension_2d);
        let size = map_size_within(self.map_size, limit);
        let mut new_map = || {
            let mut map = Image::new_target_texture(size, size, TextureFormat::Rgba16Float, None);
            map.asset_usage = RenderAssetUsages::RENDER_WORLD;
            map.texture_descriptor.usage =
                TextureUsages::RENDER_ATTACHMENT | TextureUsages::TEXTURE_BINDING;
            app.world_mut().resource_mut::<Assets<Image>>().add(map)
        };
        let cascades = std::array::from_fn(|_| new_map());
        let spots = std::array::from_fn(|_| new_map());
        let lights = app
            .world_mut()
            .resource_mut::<Assets<ShaderBuffer>>()
            .add(ShaderBuffer::new(
                &vec![0; spot::table_size()],
                RenderAssetUsages::RENDER_WORLD,
            ));
        app.insert_resource(CssmShadowMap {
            cascades,
            spots,
            lights,
            size,
        });
    }
}

/// `requested`, or the device's largest 2D texture where it is over that (with an error naming
/// the limit: wgpu would refuse the texture and Bevy would panic without saying why); at least 1.
fn map_size_within(requested: u32, limit: Option<u32>) -> u32 {
    match limit {
        Some(limit) if requested > limit => {
            error!(
                "cssm: CssmPlugin::map_size {requested} is over this device's max_texture_dimension_2d ({limit}); the coloured shadow maps are {limit} texels square"
            );
            limit
        }
        _ => requested.max(1),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_map_size_over_the_limit_is_the_limit() {
        assert_eq!(super::map_size_within(1 << 20, Some(16384)), 16384);
        assert_eq!(super::map_size_within(2048, Some(16384)), 2048);
        assert_eq!(super::map_size_within(0, None), 1);
    }

    #[test]
    fn the_changelog_has_an_entry_for_this_version() {
        let changelog = include_str!("../CHANGELOG.md");
        let entry = format!("## {}", env!("CARGO_PKG_VERSION"));
        assert!(
            changelog.lines().any(|l| l == entry),
            "examples/bevy/CHANGELOG.md has no `{entry}` entry: say what changed and how to migrate"
        );
        assert_eq!(super::kit_version(), cssm_kit::version());
    }
}
