//! The plugin's shaders, each its own file followed by the kit files its `// requires:` line
//! names (composed by `cssm-kit`; WGSL allows module-scope declarations in any order, so the
//! kit's text can follow a file's `#import`s, which naga_oil wants first): the caster pass, the
//! `cssm_bevy::visibility` library (importable by a user's material) and the receiver.

use bevy::asset::uuid_handle;
use bevy::prelude::*;
use bevy::shader::Shader;

pub const CASTER: Handle<Shader> = uuid_handle!("5f0c3c2e-3a57-4b43-9d1e-8f5a3c9b2d01");
pub const RECEIVER: Handle<Shader> = uuid_handle!("5f0c3c2e-3a57-4b43-9d1e-8f5a3c9b2d02");
pub const VISIBILITY: Handle<Shader> = uuid_handle!("5f0c3c2e-3a57-4b43-9d1e-8f5a3c9b2d03");

const CASTER_WGSL: &str = include_str!("shaders/caster.wgsl");
const RECEIVER_WGSL: &str = include_str!("shaders/receiver.wgsl");
const VISIBILITY_WGSL: &str = include_str!("shaders/visibility.wgsl");

/// `own` followed by the kit files it requires, in the kit's composition order.
pub fn compose(own: &str) -> String {
    let kit = cssm_kit::compose(&cssm_kit::requirements(own))
        .unwrap_or_else(|e| panic!("cssm-bevy's shaders name kit files that exist: {e}"));
    format!("{own}\n{kit}")
}

pub fn register(app: &mut App) {
    let mut shaders = app.world_mut().resource_mut::<Assets<Shader>>();
    for (handle, own, path) in [
        (CASTER, CASTER_WGSL, "cssm_bevy/caster.wgsl"),
        (VISIBILITY, VISIBILITY_WGSL, "cssm_bevy/visibility.wgsl"),
        (RECEIVER, RECEIVER_WGSL, "cssm_bevy/receiver.wgsl"),
    ] {
        let _ = shaders.insert(handle.id(), Shader::from_wgsl(compose(own), path));
    }
}
