//! Bad input gets a clear error that names the file and line (or the limit), never a panic.

mod common;

use std::path::{Path, PathBuf};

use cssm::scene::config::load;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, file: &str, text: &str) -> PathBuf {
    let p = d.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

fn load_err(path: &Path) -> String {
    match load(path) {
        Ok(_) => panic!("{} loaded, but it is broken", path.display()),
        Err(e) => format!("{e:#}"),
    }
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n";

#[test]
fn nan_vertex_names_file_and_line() {
    let d = dir("nan");
    let p = write(&d, "a.obj", "v 0 0 0\nv 1 NaN 0\nv 1 0 1\nf 1 2 3\n");
    let e = load_err(&p);
    assert!(e.contains("a.obj:2") && e.contains("not finite"), "{e}");
}

#[test]
fn face_index_out_of_range_names_file_and_line() {
    let d = dir("index");
    let p = write(&d, "a.obj", "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 9\n");
    let e = load_err(&p);
    assert!(e.contains("a.obj:4") && e.contains("v 9"), "{e}");
}

#[test]
fn missing_material_library_names_file_and_line() {
    let d = dir("mtllib");
    let p = write(&d, "a.obj", &format!("mtllib nowhere.mtl\n{QUAD}"));
    let e = load_err(&p);
    assert!(
        e.contains("a.obj:1") && e.contains("nowhere.mtl") && e.contains("does not exist"),
        "{e}"
    );
}

#[test]
fn transmission_out_of_range_names_the_mtl_line() {
    let d = dir("tf");
    write(&d, "a.mtl", "newmtl glass\nKd 1 1 1\nTf 1.5 0.2 0.2\n");
    let p = write(&d, "a.obj", &format!("mtllib a.mtl\nusemtl glass\n{QUAD}"));
    let e = load_err(&p);
    assert!(e.contains("a.mtl:3") && e.contains("Tf"), "{e}");
}

#[test]
fn missing_texture_names_the_mtl_line() {
    let d = dir("tex_missing");
    write(&d, "a.mtl", "newmtl leaf\nmap_d leaf_alpha.png\n");
    let p = write(&d, "a.obj", &format!("mtllib a.mtl\nusemtl leaf\n{QUAD}"));
    let e = load_err(&p);
    assert!(
        e.contains("a.mtl:2") && e.contains("leaf_alpha.png") && e.contains("does not exist"),
        "{e}"
    );
}

#[test]
fn undecodable_texture_names_the_mtl_line() {
    let d = dir("tex_corrupt");
    write(&d, "leaf.png", "this is not a png");
    write(&d, "a.mtl", "newmtl leaf\nmap_d leaf.png\n");
    let p = write(&d, "a.obj", &format!("mtllib a.mtl\nusemtl leaf\n{QUAD}"));
    let e = load_err(&p);
    assert!(
        e.contains("a.mtl:2") && e.contains("cannot decode texture"),
        "{e}"
    );
}

#[test]
fn only_degenerate_triangles_is_an_error_and_mixed_ones_are_counted() {
    let d = dir("degenerate");
    let p = write(&d, "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    let e = load_err(&p);
    assert!(e.contains("flat.obj") && e.contains("non-zero area"), "{e}");
    let p = write(
        &d,
        "mixed.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n",
    );
    let scene = load(&p).unwrap();
    assert_eq!((scene.triangle_count(), scene.dropped_degenerate), (1, 1));
}

#[test]
fn scene_file_errors_name_file_and_line() {
    let d = dir("toml");
    write(&d, "a.obj", QUAD);
    let p = write(
        &d,
        "unknown.toml",
        "obj = \"a.obj\"\nseed = 1\ncolour = 3\n",
    );
    let e = load_err(&p);
    assert!(e.contains("unknown.toml:3") && e.contains("colour"), "{e}");
    let p = write(
        &d,
        "huge.toml",
        "obj = \"a.obj\"\nshadow_map_size = 100000\n",
    );
    let e = load_err(&p);
    assert!(
        e.contains("huge.toml") && e.contains("shadow_map_size") && e.contains("8192"),
        "{e}"
    );
    let p = write(
        &d,
        "nan.toml",
        "obj = \"a.obj\"\n[light]\ntype = \"directional\"\ndirection = [0.0, nan, 0.0]\n",
    );
    let e = load_err(&p);
    assert!(
        e.contains("nan.toml") && e.contains("light.direction"),
        "{e}"
    );
    let p = write(
        &d,
        "spot.toml",
        "obj = \"a.obj\"\n[light]\ntype = \"spot\"\n",
    );
    let e = load_err(&p);
    assert!(e.contains("light.position"), "{e}");
}

#[test]
fn probe_points_errors_name_file_and_line() {
    let e = cssm::receivers::probe::parse_points("p.csv", "1,2,3\n# note\n4,five,6\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.csv:3") && e.contains("five"), "{e}");
    let e = cssm::receivers::probe::parse_points("p.csv", "1,2\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.csv:1") && e.contains("x,y,z"), "{e}");
    let e = cssm::receivers::probe::parse_points("p.csv", "1,inf,2\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.csv:1") && e.contains("not finite"), "{e}");
}

#[test]
fn wgpu_validation_errors_become_errors_that_name_the_pass() {
    let ctx = common::context();
    // MAP_READ may only be combined with COPY_DST: wgpu rejects this buffer.
    let r = ctx.checked("deliberately invalid buffer", || {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("invalid"),
            size: 64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    });
    let e = format!("{:#}", r.expect_err("wgpu must reject the buffer"));
    assert!(e.starts_with("deliberately invalid buffer:"), "{e}");
}

#[test]
fn absurd_shadow_map_size_is_refused_with_the_limit() {
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: 1 << 20,
        ..Default::default()
    };
    let e = format!(
        "{:#}",
        cssm::methods::create("cssm2", &ctx, &gpu_scene, &options)
            .err()
            .expect("refused")
    );
    assert!(
        e.contains("1048576") && e.contains("max_texture_dimension_2d"),
        "{e}"
    );
    let e = format!(
        "{:#}",
        cssm::methods::create("nope", &ctx, &gpu_scene, &Default::default())
            .err()
            .expect("refused")
    );
    assert!(e.contains("unknown method") && e.contains("cssm2"), "{e}");
}

#[test]
fn malformed_particle_lines_and_fog_tables_name_the_file_and_line() {
    let d = dir("particles");
    write(&d, "a.obj", QUAD);
    for (csv, wants) in [
        ("0,1,0,0.5\n0,1,0\n", ("p.csv:2", "fields")),
        ("0,1,0,0.5\n0,1,x,0.5\n", ("p.csv:2", "not a number")),
        ("0,1,0,-1\n", ("p.csv:1", "radius")),
        ("0,1,0,0.5,1.5\n", ("p.csv:1", "[0, 1]")),
        ("0,NaN,0,0.5\n", ("p.csv:1", "not finite")),
        ("# nothing\n", ("p.csv", "no particles")),
    ] {
        write(&d, "p.csv", csv);
        let s = write(
            &d,
            "s.toml",
            "obj = \"a.obj\"\n[[particles]]\npoints = \"p.csv\"\n",
        );
        let e = load_err(&s);
        assert!(e.contains(wants.0) && e.contains(wants.1), "{csv:?}: {e}");
    }
    write(&d, "p.csv", "0,1,0,0.5\n");
    for (fog, wants) in [
        ("[fog]\nplanes = 0\ndensity = 0.1\n", "fog.planes"),
        ("[fog]\ndensity = -1.0\n", "fog.density"),
        ("[fog]\ndensity = 0.1\nanisotropy = 1.0\n", "fog.anisotropy"),
        ("[fog]\ndensity = 0.1\nmethod = \"volumes\"\n", "fog.method"),
    ] {
        let s = write(&d, "f.toml", &format!("obj = \"a.obj\"\n{fog}"));
        let e = load_err(&s);
        assert!(e.contains("f.toml") && e.contains(wants), "{fog:?}: {e}");
    }
    let s = write(
        &d,
        "t.toml",
        "obj = \"a.obj\"\n[[particles]]\npoints = \"p.csv\"\ntexture = \"nowhere.png\"\n",
    );
    let e = load_err(&s);
    assert!(e.contains("t.toml") && e.contains("nowhere.png"), "{e}");
}

#[test]
fn a_readback_that_times_out_is_an_error_naming_the_wait() {
    let ctx = common::context();
    let scene = common::load("scenes/bottles/bottles.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    ctx.wait("upload").unwrap();
    let method = cssm::methods::create(
        "cssm2",
        &ctx,
        &gpu_scene,
        &cssm::methods::MethodOptions {
            shadow_map_size: 4096,
            ..Default::default()
        },
    )
    .unwrap();
    // Two frames of work queued, then a wait of one nanosecond.
    for seed in 0..2 {
        method
            .generate(
                &ctx,
                &gpu_scene,
                &scene.shadow_light(),
                seed,
                &mut cssm::gpu::PassTimer::disabled(),
            )
            .unwrap();
    }
    ctx.set_timeout(std::time::Duration::from_nanos(1));
    let e = format!("{:#}", ctx.wait("shadow readback").expect_err("timed out"));
    assert!(
        e.starts_with("shadow readback:") && e.contains("CSSM_GPU_TIMEOUT_S"),
        "{e}"
    );
    ctx.set_timeout(std::time::Duration::from_secs(60));
    ctx.wait("drain").unwrap();
}

#[test]
fn a_lost_device_is_an_error_naming_the_pass_not_a_panic() {
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let method = cssm::methods::create("cssm2", &ctx, &gpu_scene, &Default::default()).unwrap();
    ctx.device.destroy();
    let r = method.generate(
        &ctx,
        &gpu_scene,
        &scene.shadow_light(),
        1,
        &mut cssm::gpu::PassTimer::disabled(),
    );
    let r = r.and_then(|()| ctx.wait("after the device was destroyed"));
    let e = format!("{:#}", r.expect_err("a destroyed device cannot render"));
    // wgpu reports the loss at the next poll, so the error names the wait (or the pass, had the
    // loss come before it was recorded).
    assert!(
        e.contains("device was lost") && (e.contains("cssm2") || e.starts_with("after the device")),
        "{e}"
    );
}

/// The deep shadow map's fragment budget: running out fails the frame with the count (never an
/// incomplete map used silently), and an absurd budget is refused with the device limit.
#[test]
fn deep_shadow_map_over_budget_is_an_error_with_the_count() {
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let options = |budget| cssm::methods::MethodOptions {
        shadow_map_size: 256,
        deep_budget: Some(budget),
        ..Default::default()
    };
    let light = scene.shadow_light();
    let mut timer = cssm::gpu::PassTimer::disabled();
    let method = cssm::methods::create("deep", &ctx, &gpu_scene, &options(100)).unwrap();
    let e = format!(
        "{:#}",
        method
            .generate(&ctx, &gpu_scene, &light, 1, &mut timer)
            .expect_err("100 nodes cannot hold the board's glass")
    );
    assert!(
        e.contains("budget is 100 nodes") && e.contains("--deep-budget"),
        "{e}"
    );
    // Enough for every fragment: generated, and the count is in the description.
    let method = cssm::methods::create("deep", &ctx, &gpu_scene, &options(1 << 20)).unwrap();
    method
        .generate(&ctx, &gpu_scene, &light, 1, &mut timer)
        .unwrap();
    assert!(
        method.describe().contains("of 1048576 nodes used"),
        "{}",
        method.describe()
    );
    let e = format!(
        "{:#}",
        cssm::methods::create("deep", &ctx, &gpu_scene, &options(1 << 40))
            .err()
            .expect("refused")
    );
    assert!(e.contains("max_storage_buffer_binding_size"), "{e}");
}
