//! Renders a scene headless with the kit's coloured shadows, writes the image (the mean of 16
//! seeds) and reports the frame time with the kit against Bevy's own shadows (the glass handed to
//! Bevy's shadow pass, which casts it opaque), same run:
//!
//! ```sh
//! cargo run --profile ci -p cssm-bevy-demo -- out/bevy.png                    # the demo scene
//! cargo run --profile ci -p cssm-bevy-demo -- --gltf scenes/gltf_panes/gltf_panes.gltf --size 1280x720 out/panes.png
//! cargo run --profile ci -p cssm-bevy-demo -- --scene scenes/shared/sibenik.toml out/sibenik.png
//! cargo run --profile ci -p cssm-bevy-demo -- --instances 10000 --size 1280x720 out/field.png
//! ```

use std::path::Path;
use std::time::Instant;

use bevy::render::renderer::RenderDevice;
use bevy::render::RenderApp;
use cssm_bevy_demo::headless::{DemoApp, Frame};

const USAGE: &str = "usage: cssm-bevy-demo [--gltf FILE.gltf | --scene FILE.toml | --instances N] [--size WxH] [--map N] [--frames N] [OUT.png]

  (neither)          the demo scene: two coloured panes over a floor and an opaque box
  --gltf FILE        a glTF's default scene through Bevy's glTF loader, its own camera and lights
                     (shadows turned on), nothing per entity: the plugin finds the glass; a file
                     without a camera (a model) gets one framing it, a floor and, without a light,
                     a sun
  --scene FILE       a harness scene file (scenes/*.toml: its OBJ or glTF, directional light, camera)
  --instances N      the demo's floor under N glass squares (N a square number: one mesh, one
                     material, instanced by Bevy) above the camera, out of its view; reports the
                     peak resident memory too
  --size WxH         image size (W a multiple of 32; default 512x384, a scene file's aspect at 512)
  --map N            each cascade's coloured map, N^2 texels (default 1024; a scene file's, at most 2048)
  --frames N         frames per timed block (default 40; 4 blocks, the kit's and Bevy's alternating)
  OUT.png            the image (default out/bevy.png)";

struct Options {
    gltf: Option<String>,
    scene: Option<String>,
    instances: Option<u32>,
    size: Option<(u32, u32)>,
    map: Option<u32>,
    frames: usize,
    out: String,
}

fn fail(message: &str) -> ! {
    eprintln!("cssm-bevy-demo: {message}\n\n{USAGE}");
    std::process::exit(2);
}

fn options() -> Options {
    let mut o = Options {
        gltf: None,
        scene: None,
        instances: None,
        size: None,
        map: None,
        frames: 40,
        out: "out/bevy.png".into(),
    };
    let mut args = std::env::args().skip(1);
    let mut positional = Vec::new();
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .unwrap_or_else(|| fail(&format!("{name} needs a value")))
        };
        match a.as_str() {
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            "--gltf" => o.gltf = Some(value("--gltf")),
            "--scene" => o.scene = Some(value("--scene")),
            "--instances" => {
                let v = value("--instances");
                let side = v
                    .parse::<u32>()
                    .ok()
                    .map(|n| ((n as f64).sqrt().round() as u32, n))
                    .filter(|(side, n)| *n > 0 && side * side == *n);
                match side {
                    Some((side, _)) => o.instances = Some(side),
                    None => fail(&format!(
                        "--instances {v}: want a positive square number (the squares stand in a square grid)"
                    )),
                }
            }
            "--size" => {
                let v = value("--size");
                let parsed = v
                    .split_once('x')
                    .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)));
                match parsed {
                    Some((w, h)) if w > 0 && h > 0 && w % 32 == 0 => o.size = Some((w, h)),
                    _ => fail(&format!("--size {v}: want WxH, W a positive multiple of 32 (Rgba16Float readback rows)")),
                }
            }
            "--map" => {
                let v = value("--map");
                o.map = Some(v.parse().ok().filter(|n| *n > 0).unwrap_or_else(|| {
                    fail(&format!("--map {v}: want a positive number of texels"))
                }));
            }
            "--frames" => {
                let v = value("--frames");
                o.frames = v
                    .parse()
                    .ok()
                    .filter(|n| *n > 0)
                    .unwrap_or_else(|| fail(&format!("--frames {v}: want a positive number")));
            }
            s if s.starts_with('-') => fail(&format!("unknown option {s}")),
            _ => positional.push(a),
        }
    }
    if [o.gltf.is_some(), o.scene.is_some(), o.instances.is_some()]
        .iter()
        .filter(|x| **x)
        .count()
        > 1
    {
        fail("--gltf, --scene and --instances are three scenes: give one");
    }
    match positional.len() {
        0 => {}
        1 => o.out = positional.remove(0),
        _ => fail("one output image"),
    }
    o
}

const SEEDS: u32 = 16;

fn main() {
    let o = options();
    let (mut demo, what) = if let Some(path) = &o.gltf {
        if !Path::new(path).is_file() {
            fail(&format!("{path}: no such file"));
        }
        let (w, h) = o.size.unwrap_or((512, 384));
        let map = o.map.unwrap_or(1024);
        (
            DemoApp::gltf(w, h, map, Path::new(path), None),
            path.clone(),
        )
    } else if let Some(path) = &o.scene {
        let scene = cssm_bevy_demo::scene_file::load(Path::new(path))
            .unwrap_or_else(|e| fail(&format!("{e:#}")));
        let map = o.map.unwrap_or(scene.shadow_map_size.min(2048));
        let (w, h) = o.size.unwrap_or_else(|| {
            // The scene's aspect at 512 wide (rows of 32-pixel multiples for readback).
            let (w, h) = scene.image_size;
            (512, ((512.0 * h as f32 / w as f32).round() as u32).max(1))
        });
        let demo = DemoApp::with_scene(w, h, map, |c, m, mat, target| {
            cssm_bevy_demo::scene_file::spawn(&scene, c, m, mat, target)
        });
        (demo, path.clone())
    } else if let Some(side) = o.instances {
        let (w, h) = o.size.unwrap_or((512, 384));
        let demo = DemoApp::with_scene(w, h, o.map.unwrap_or(1024), |c, m, mat, target| {
            cssm_bevy_demo::demo::spawn_stage(c, m, mat, Some(target));
            cssm_bevy_demo::demo::spawn_field(c, m, mat, side);
        });
        (demo, format!("{} glass instances", side * side))
    } else {
        let (w, h) = o.size.unwrap_or((512, 384));
        (
            DemoApp::new(w, h, o.map.unwrap_or(1024)),
            "the demo scene".into(),
        )
    };
    println!(
        "cssm-bevy {} (kit {}), adapter: {}",
        env!("CARGO_PKG_VERSION"),
        cssm_bevy::kit_version(),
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
    save(&mean, &o.out);
    println!(
        "wrote {}: {what}, {}x{}, the mean of {SEEDS} seeds",
        o.out, demo.width, demo.height
    );

    // Frame time, same run: each update waits for the GPU, so the time covers Bevy's whole frame
    // (its shadow pass, the kit's caster pass when on, the main pass and the readback copy).
    // Blocks of `frames` frames, the kit's and Bevy's own alternating twice, so drift affects
    // both alike; a switch settles for 4 frames before a block.
    let map = demo.app.world().resource::<cssm_bevy::CssmShadowMap>().size;
    let mut times = [Vec::new(), Vec::new()];
    for kit in [true, false, true, false] {
        demo.bevy_casts_glass(!kit);
        demo.frame(4);
        for _ in 0..o.frames {
            let t = Instant::now();
            demo.app.update();
            let device = demo
                .app
                .sub_app(RenderApp)
                .world()
                .resource::<RenderDevice>();
            let _ = device.poll(bevy::render::render_resource::PollType::wait_indefinitely());
            times[kit as usize].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let median = |t: &mut Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let kit = median(&mut times[1]);
    let bevy = median(&mut times[0]);
    println!(
        "frame time (median of {} frames each, {}x{}, {map}^2 maps per cascade): {kit:.1} ms with the kit's shadows, {bevy:.1} ms with Bevy's own (the glass casting opaque): {:.2}x",
        2 * o.frames,
        demo.width,
        demo.height,
        kit / bevy
    );
    if let Some(peak) = peak_resident_memory() {
        println!("peak resident memory: {peak} (the whole process: Bevy, lavapipe's GPU memory and the harness)");
    }
}

/// VmHWM of /proc/self/status (Linux), as it says it (e.g. "812345 kB").
fn peak_resident_memory() -> Option<String> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .map(|v| v.trim().to_string())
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
    if let Some(dir) = Path::new(path)
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
    {
        let _ = std::fs::create_dir_all(dir);
    }
    write_png(Path::new(path), frame.width, frame.height, &rgba8)
        .unwrap_or_else(|e| fail(&format!("{path}: {e:#}")));
}
