//! What the tests share: the scene, floor points, the harness's exact reference at them, and
//! the kit-on over kit-off ratio over seeds with its bound.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use bevy::prelude::*;
use cssm_bevy_demo::headless::{DemoApp, Frame};

pub const WIDTH: u32 = 512;
pub const HEIGHT: u32 = 288;
pub const SEEDS: u32 = 16;
/// Frames read back after a change before one is kept: a readback trails its frame by an
/// update, and a changed receiver material reaches the GPU an update later (measured: with 2,
/// the first frame after enabling the kit still showed Bevy's lighting alone).
pub const SETTLE: u64 = 4;

/// Held by every test for its whole run, so that one Bevy app renders at a time, as when each
/// test was its own binary: apps side by side would share 2 cores and lavapipe's memory (a glTF
/// app's peak is several GB), and a test's frame times and settle counts assume the machine.
pub fn one_app_at_a_time() -> MutexGuard<'static, ()> {
    static ONE_APP: Mutex<()> = Mutex::new(());
    // A failed test poisons the lock; the next test still runs, on a fresh app.
    ONE_APP
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

pub fn scenes() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../scenes")
}

/// A floor point (y = 0) named by what lies above it.
pub struct Point {
    pub name: &'static str,
    pub world: Vec3,
    /// Pixels either side: 0 far away, where the floor is seen at a grazing angle.
    pub radius: i32,
}

pub const fn point(name: &'static str, x: f32, z: f32, radius: i32) -> Point {
    Point {
        name,
        world: Vec3::new(x, 0.0, z),
        radius,
    }
}

/// The mean over a (2r + 1)^2 patch.
pub fn patch(frame: &Frame, at: Vec2, r: i32) -> Vec3 {
    let mut sum = Vec3::ZERO;
    for dy in -r..=r {
        for dx in -r..=r {
            let p = frame.at((at.x as i32 + dx) as u32, (at.y as i32 + dy) as u32);
            sum += Vec3::new(p[0], p[1], p[2]);
        }
    }
    sum / ((2 * r + 1) * (2 * r + 1)) as f32
}

/// A harness scene file (its glTF, light and camera as the harness reads them).
pub fn harness_scene(path: &Path) -> cssm::scene::Scene {
    cssm::scene::config::load(path).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()))
}

/// The harness's exact visibility at each point, from its own read of the glTF.
pub fn reference(scene: &cssm::scene::Scene, points: &[Point]) -> Vec<Vec3> {
    let reference = cssm::reference::Reference::new(scene);
    points
        .iter()
        .map(|p| {
            let v = reference.visibility(glam30::Vec3::from_array(p.world.to_array()));
            Vec3::from_array(v.to_array())
        })
        .collect()
}

/// Where each point lands in the image, each inside it with its patch.
pub fn pixels(demo: &mut DemoApp, points: &[Point]) -> Vec<Vec2> {
    points
        .iter()
        .map(|p| {
            let at = demo
                .pixel(p.world)
                .unwrap_or_else(|| panic!("{} is in view", p.name));
            let r = p.radius as f32 + 1.0;
            assert!(
                at.x >= r
                    && at.y >= r
                    && at.x < demo.width as f32 - r
                    && at.y < demo.height as f32 - r,
                "{} at {at} is inside the image",
                p.name
            );
            at
        })
        .collect()
}

/// Each point's radiance with the kit's shadows over its radiance without, one sample per seed
/// (Bevy's shading cancels; the glass is a NotShadowCaster in both frames), and the last frame
/// with the kit's shadows.
pub fn ratios(demo: &mut DemoApp, points: &[Point], at: &[Vec2]) -> (Vec<Vec<Vec3>>, Frame) {
    demo.settings().enabled = false;
    let bevy_only = demo.frame(SETTLE);
    demo.settings().enabled = true;
    let mut ratios = vec![Vec::new(); points.len()];
    let mut last = None;
    for seed in 0..SEEDS {
        demo.settings().seed = seed;
        let frame = demo.frame(SETTLE);
        for (i, (p, at)) in points.iter().zip(at).enumerate() {
            ratios[i].push(patch(&frame, *at, p.radius) / patch(&bevy_only, *at, p.radius));
        }
        last = Some(frame);
    }
    (ratios, last.expect("frames were read"))
}

/// The mean of one point's samples and its bound: 5 standard errors over the seeds plus `slack`.
pub fn mean_and_bound(samples: &[Vec3], slack: f32) -> (Vec3, Vec3) {
    let n = samples.len() as f32;
    let mean = samples.iter().copied().sum::<Vec3>() / n;
    let var = samples
        .iter()
        .map(|s| (*s - mean) * (*s - mean))
        .sum::<Vec3>()
        / (n - 1.0);
    let se = (var / n).powf(0.5);
    (mean, se * 5.0 + Vec3::splat(slack))
}

/// The points whose mean ratio is off the expected value by more than 5 standard errors over the
/// seeds plus 0.03 (the 13-tap filter's reach over a pane's edge, and 16 seeds estimating the
/// standard error loosely: the three.js test's bound, tests/web/three.mjs).
pub fn off_reference(
    points: &[Point],
    ratios: &[Vec<Vec3>],
    expected: &[Vec3],
) -> Vec<&'static str> {
    let mut failures = Vec::new();
    for ((p, samples), expected) in points.iter().zip(ratios).zip(expected) {
        let (mean, bound) = mean_and_bound(samples, 0.03);
        let ok = (mean - *expected).abs().cmple(bound).all();
        eprintln!(
            "{:>36}: {mean:.3} expected {expected:.3} (bound {bound:.3}){}",
            p.name,
            if ok { "" } else { "  FAIL" }
        );
        if !ok {
            failures.push(p.name);
        }
    }
    failures
}
