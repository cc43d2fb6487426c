//! A map size over the device's limit is refused with a message naming the limit, and the plugin
//! draws maps the device can hold instead of Bevy panicking on a texture wgpu refuses.

use bevy::render::renderer::RenderDevice;
use bevy::render::RenderApp;
use cssm_bevy::CssmShadowMap;
use cssm_bevy_demo::headless::DemoApp;

#[test]
fn a_map_size_over_the_device_limit_becomes_the_limit() {
    let _app = crate::common::one_app_at_a_time();
    // A device that holds 2D textures up to 4096 texels (the adapter's own limit is larger, and
    // four maps at it would take gigabytes of lavapipe's memory).
    let mut demo = DemoApp::with_texture_limit(64, 48, 1 << 20, 4096);
    let limit = demo
        .app
        .sub_app(RenderApp)
        .world()
        .resource::<RenderDevice>()
        .limits()
        .max_texture_dimension_2d;
    let size = demo.app.world().resource::<CssmShadowMap>().size;
    eprintln!("adapter: {}; limit {limit}, maps {size}", demo.adapter());
    assert_eq!(limit, 4096, "the device took the constrained limit");
    assert_eq!(size, limit, "the maps are the device's largest");
    // And the app renders with them.
    let frame = demo.frame(2);
    assert_eq!(frame.rgba.len(), 64 * 48);
}
