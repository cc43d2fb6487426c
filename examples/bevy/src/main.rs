//! Renders the demo scene headless (two coloured panes over a floor, an opaque box) with the kit's
//! coloured shadows and without, writes the image and reports the frame time of each:
//!
//! ```sh
//! cargo run --release -p cssm-bevy -- out/bevy.png
//! ```

use std::time::Instant;

use bevy::render::renderer::RenderDevice;
use bevy::render::RenderApp;
use cssm_bevy::headless::{DemoApp, Frame};

const WIDTH: u32 = 512;
const HEIGHT: u32 = 384;
const FRAMES: usize = 40;
const SEEDS: u32 = 16;

fn main() {
    // cssm-bevy [--scene FILE.toml] [OUT.png]: the demo scene, or a harness scene file (its
    // directional light and camera; e.g. scenes/shared/sibenik.toml with ../shared beside the
    // repository).
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let scene = match args.iter().position(|a| a == "--scene") {
        Some(i) if i + 1 < args.len() => {
            let path = args.remove(i + 1);
            args.remove(i);
            match cssm_bevy::scene_file::load(std::path::Path::new(&path)) {
                Ok(s) => Some(s),
                Err(e) => {
                    eprintln!("cssm-bevy: {e:#}");
                    std::process::exit(2);
                }
            }
        }
        Some(_) => {
            eprintln!("cssm-bevy: --scene needs a scene file");
            std::process::exit(2);
        }
        None => None,
    };
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "out/bevy.png".into());
    let map_size = scene.as_ref().map_or(1024, |s| s.shadow_map_size.min(2048));
    let mut demo = match &scene {
        None => DemoApp::new(WIDTH, HEIGHT, map_size),
        Some(scene) => {
            // The scene's aspect at the demo's width (rows of 32-pixel multiples for readback).
            let (w, h) = scene.image_size;
            let height = ((WIDTH as f32 * h as f32 / w as f32 / 32.0).round() as u32).max(1) * 32;
            DemoApp::with_scene(WIDTH, height, map_size, |c, m, mat, target| {
                cssm_bevy::scene_file::spawn(scene, c, m, mat, target)
            })
        }
    };
    println!(
        "cssm-bevy {} (kit {}), adapter: {}",
        env!("CARGO_PKG_VERSION"),
        cssm_kit::version(),
        demo.adapter()
    );
    // The picture is the mean of SEEDS frames, one seed each (what a history or TAA converges
    // to); a single frame shows CSSM2's noise.
    let mut mean = demo.frame(4);
    for seed in 1..SEEDS {
        demo.settings().seed = seed;
        let frame = demo.frame(4);
        for (m, f) in mean.rgba.iter_mut().zip(&frame.rgba) {
            for c in 0..4 {
                m[c] += f[c];
            }
        }
    }
    mean.rgba
        .iter_mut()
        .flatten()
        .for_each(|v| *v /= SEEDS as f32);
    save(&mean, &out);
    println!(
        "wrote {out}: {}x{}, the mean of {SEEDS} seeds: coloured shadows of Bevy's StandardMaterial glass",
        demo.width, demo.height
    );

    // Frame time, same run: each update waits for the GPU, so the time covers Bevy's whole frame
    // (its shadow pass, the kit's caster pass when on, the main pass and the readback copy).
    // Blocks of FRAMES frames, on and off alternating twice, so drift affects both alike.
    let mut times = [Vec::new(), Vec::new()];
    for enabled in [true, false, true, false] {
        demo.settings().enabled = enabled;
        demo.frame(4);
        for _ in 0..FRAMES {
            let t = Instant::now();
            demo.app.update();
            let device = demo
                .app
                .sub_app(RenderApp)
                .world()
                .resource::<RenderDevice>();
            let _ = device.poll(bevy::render::render_resource::PollType::wait_indefinitely());
            times[enabled as usize].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let median = |t: &mut Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let on = median(&mut times[1]);
    let off = median(&mut times[0]);
    println!(
        "frame time (median of {} frames, {}x{}, {}^2 map): {on:.1} ms with the kit's shadows, {off:.1} ms without ({:.2}x)",
        2 * FRAMES,
        demo.width,
        demo.height,
        map_size,
        on / off
    );
}

fn save(frame: &Frame, path: &str) {
    use cssm::plot::image_io::{to_srgb8, write_png};
    let rgba8: Vec<u8> = frame
        .rgba
        .iter()
        .flat_map(|p| {
            let [r, g, b] = to_srgb8([p[0], p[1], p[2]]);
            [r, g, b, 255]
        })
        .collect();
    write_png(
        std::path::Path::new(path),
        frame.width,
        frame.height,
        &rgba8,
    )
    .unwrap_or_else(|e| panic!("{e:#}"));
}
