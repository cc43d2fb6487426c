//! Issue 10's fuzzing, bounded to stay in the suite's time budget: proptest feeds the readers
//! (OBJ with its MTL, MTL alone, scene TOML, particle CSV, probe-points CSV) token soup built from
//! their own keywords and hostile numbers (NaN, inf, huge, denormal, negative indices), many
//! cases per run with a fixed seed, so failures replay. Each must return Ok or an error naming the
//! file; never panic, never hang (every case runs on a thread with a deadline). Longer runs:
//! CSSM_FUZZ_CASES=N (docs/stability.md says how long they ran and what they found).

mod common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("fuzz")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `f` on a thread and fails the case if it panics or takes longer than 10 s.
fn bounded<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(10)) {
        Ok(v) => {
            handle.join().unwrap();
            v
        }
        Err(_) => {
            if handle.join().is_err() {
                panic!("{what}: the reader panicked");
            }
            panic!("{what}: the reader took more than 10 s");
        }
    }
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f32>().prop_map(|v| format!("{v}")),
        (-5i64..40).prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e39".to_string()),
        Just("1e-45".to_string()),
        Just("-0".to_string()),
        Just("99999999999999999999".to_string()),
        Just("".to_string()),
        Just("x".to_string()),
    ]
}

fn line(keywords: &'static [&'static str]) -> impl Strategy<Value = String> {
    (
        proptest::sample::select(keywords),
        proptest::collection::vec(number(), 0..5),
        proptest::sample::select(&[" ", "/", "//", ",", "\t"][..]),
    )
        .prop_map(|(k, nums, sep)| format!("{k} {}", nums.join(sep)))
}

fn text(keywords: &'static [&'static str]) -> impl Strategy<Value = String> {
    proptest::collection::vec(line(keywords), 0..30).prop_map(|l| l.join("\n"))
}

const OBJ_KEYS: &[&str] = &[
    "v",
    "vn",
    "vt",
    "f",
    "f",
    "usemtl m",
    "usemtl missing",
    "o x",
    "g",
    "s 1",
    "l",
    "mtllib fuzz.mtl",
    "#",
];
const MTL_KEYS: &[&str] = &[
    "newmtl m",
    "Kd",
    "Ks",
    "Tf",
    "d",
    "Tr",
    "Ns",
    "illum",
    "map_d",
    "map_Kd missing.png",
    "Tf_spectral",
    "Ni",
    "#",
];

/// `cases` per run, or CSSM_FUZZ_CASES (for the long runs docs/stability.md reports).
fn runner(cases: u32) -> TestRunner {
    let cases = std::env::var("CSSM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

fn assert_names(result: anyhow::Result<()>, file: &Path) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        let text = format!("{e:#}");
        let name = file.file_name().unwrap().to_string_lossy();
        prop_assert!(
            text.contains(name.as_ref()),
            "error does not name {name}: {text}"
        );
    }
    Ok(())
}

#[test]
fn obj_and_mtl_readers_never_panic_and_name_the_file() {
    let dir = scratch("obj");
    runner(96)
        .run(&(text(OBJ_KEYS), text(MTL_KEYS)), |(obj, mtl)| {
            let obj_path = dir.join("fuzz.obj");
            std::fs::write(&obj_path, &obj).unwrap();
            std::fs::write(dir.join("fuzz.mtl"), &mtl).unwrap();
            let p = obj_path.clone();
            let result = bounded("OBJ", move || cssm::scene::config::load(&p).map(|_| ()));
            assert_names(result, &obj_path)
        })
        .unwrap();
}

#[test]
fn mtl_parser_never_panics_and_names_the_file() {
    runner(256)
        .run(&text(MTL_KEYS), |mtl| {
            let path = PathBuf::from("fuzz.mtl");
            let result = bounded("MTL", move || {
                cssm::scene::mtl::parse(Path::new("fuzz.mtl"), &mtl).map(|_| ())
            });
            assert_names(result, &path)
        })
        .unwrap();
}

#[test]
fn csv_readers_never_panic_and_name_the_file() {
    runner(256)
        .run(&text(&["", "", "#", "0"]), |csv| {
            let (a, b) = (csv.clone(), csv);
            let particles = bounded("particles CSV", move || {
                cssm::scene::particles::parse_csv("fuzz.csv", &a, 1.0, glam::Vec3::ZERO).map(|_| ())
            });
            assert_names(particles, Path::new("fuzz.csv"))?;
            let points = bounded("points CSV", move || {
                cssm::receivers::probe::parse_points("points.csv", &b).map(|_| ())
            });
            assert_names(points, Path::new("points.csv"))
        })
        .unwrap();
}

#[test]
fn scene_files_never_panic_and_name_the_file() {
    let dir = scratch("toml");
    // A valid OBJ beside the scene file, so the TOML's own fields are what varies.
    std::fs::write(
        dir.join("board.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n",
    )
    .unwrap();
    let key = proptest::sample::select(
        &[
            "seed",
            "shadow_map_size",
            "image_size",
            "ambient",
            "obj",
            "[light]",
            "type",
            "direction",
            "color",
            "position",
            "cone_angle_deg",
            "[camera]",
            "target",
            "fov_y_deg",
            "[shadow]",
            "depth_bias",
            "slope_bias",
            "[[marks]]",
            "name",
            "point",
            "normal",
            "[fog]",
            "planes",
            "[[particles]]",
            "csv",
            "[ground]",
            "[materials.\"m\"]",
        ][..],
    );
    let value = prop_oneof![
        number(),
        number().prop_map(|n| format!("[{n}, {n}, {n}]")),
        number().prop_map(|n| format!("[{n}, {n}]")),
        Just("\"board.obj\"".to_string()),
        Just("\"spot\"".to_string()),
        Just("\"missing.csv\"".to_string()),
        Just("[".to_string()),
    ];
    let entries = proptest::collection::vec((key, value), 0..16).prop_map(|kv| {
        let mut s = String::from("obj = \"board.obj\"\n");
        for (k, v) in kv {
            if k.starts_with('[') {
                s.push_str(&format!("{k}\n"));
            } else {
                s.push_str(&format!("{k} = {v}\n"));
            }
        }
        s
    });
    runner(160)
        .run(&entries, |toml| {
            let path = dir.join("fuzz.toml");
            std::fs::write(&path, &toml).unwrap();
            let p = path.clone();
            let result = bounded("scene TOML", move || {
                cssm::scene::config::load(&p).map(|_| ())
            });
            assert_names(result, &path)
        })
        .unwrap();
}
