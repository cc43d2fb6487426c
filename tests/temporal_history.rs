//! The kit's temporal accumulation (wgsl/temporal_visibility.wgsl, run by
//! receivers/temporal_history.rs) on the analytic board, against what it must do (issue 19,
//! item 6): with a still camera and light it converges to the mean over seeds, within the
//! binomial bound of the exponential blend; when the shadows jump (the light turns at once, as a
//! moving occluder would move them) no ghost of the old shadow is left one frame later but on
//! the new shadow edges, where it fades with the blend (0.9^n at weight 0.1: 29 frames to 0.05),
//! and, with the light's motion fed (wgsl/shadow_motion.wgsl), not there either where a caster
//! is in front.

mod common;

use cssm::gpu::scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::receivers::shading_points::{self, BufferPipelines, Population, ShadingPoints};
use cssm::receivers::shadow_motion::ShadowMotion;
use cssm::receivers::temporal_history::TemporalHistory;
use cssm::scene::Scene;
use glam::Vec3;

fn board() -> Scene {
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (160, 90);
    scene
}

/// Each frame's raw visibility and the history's output after it, at every pixel, for `algo`
/// over `scenes` (one per frame: its light and seed), blend weight `blend`.
fn frames(
    algo: &str,
    scenes: &[Scene],
    blend: f32,
    noise_clamp: f32,
) -> (Vec<Vec<Vec3>>, Vec<Vec<Vec3>>, Vec<usize>) {
    frames_under(algo, scenes, blend, noise_clamp, None)
}

/// `frames`, the history fed each pixel's shadow motion (wgsl/shadow_motion.wgsl over a
/// Williams map, harness/src/receivers/shadow_motion.rs) and bounded to `max_lag` filter radii
/// when given; without, the motion input is 0 (a still light).
fn frames_under(
    algo: &str,
    scenes: &[Scene],
    blend: f32,
    noise_clamp: f32,
    max_lag: Option<f32>,
) -> (Vec<Vec<Vec3>>, Vec<Vec<Vec3>>, Vec<usize>) {
    let ctx = common::context();
    let first = &scenes[0];
    let gpu_scene = GpuScene::upload(&ctx, first).unwrap();
    let options = MethodOptions {
        shadow_map_size: first.shadow_map_size,
        ..Default::default()
    };
    let method = methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
    let pipelines = BufferPipelines::new(&ctx, &gpu_scene, method.as_ref()).unwrap();
    let points =
        ShadingPoints::find_population(&ctx, first, &gpu_scene, Population::Opaque).unwrap();
    let (w, h) = first.image_size;
    let history = TemporalHistory::new(
        &ctx,
        w,
        h,
        &points.positions,
        noise_clamp,
        max_lag.unwrap_or(0.0),
    )
    .unwrap();
    let motion = max_lag
        .map(|_| ShadowMotion::new(&ctx, &gpu_scene, &options, points.positions.len()).unwrap());
    let radius = methods::filter_radius_texels(method.as_ref(), &options).unwrap();
    let clip = first.clip_from_world();
    let (mut raw, mut filtered) = (Vec::new(), Vec::new());
    let mut previous_light = first.shadow_light().light_from_world;
    for s in scenes {
        let radii = motion.as_ref().map(|m| {
            let at = (&points.positions[..], &points.normals[..]);
            m.radii(&ctx, s, &gpu_scene, at, previous_light, radius)
                .unwrap()
        });
        previous_light = s.shadow_light().light_from_world;
        let (v, _) = shading_points::method_visibility(
            &ctx,
            s,
            &gpu_scene,
            method.as_ref(),
            &pipelines,
            Population::Opaque,
        )
        .unwrap();
        filtered.push(
            history
                .accumulate(&ctx, &v, radii.as_deref(), clip, clip, blend)
                .unwrap(),
        );
        raw.push(v);
    }
    (raw, filtered, points.measured())
}

#[test]
fn a_still_view_converges_to_the_mean_over_seeds_within_the_binomial_bound() {
    const FRAMES: u32 = 48;
    const BLEND: f32 = 0.1;
    let scenes: Vec<Scene> = (0..FRAMES)
        .map(|f| {
            let mut s = board();
            s.seed = 1 + f;
            s
        })
        .collect();
    // The plain exponential blend (no noise clamp) first: its variance is the bound below.
    let (raw, filtered, points) = frames("cssm2", &scenes, BLEND, 0.0);
    let last = filtered.last().unwrap();
    // The exponential blend's steady-state variance is sigma^2 blend / (2 - blend); one frame's
    // sigma^2 is at most p (1 - p) / 13 (13 taps, each lit with probability p); the mean over
    // the frames adds sigma^2 / FRAMES. 5 of their standard deviations, per point and channel;
    // the neighbourhood clamp may only pull the history towards the current frame, whose mean is
    // the same, so it must stay inside too.
    let ema = BLEND as f64 / (2.0 - BLEND as f64);
    let mut worst: f64 = 0.0;
    let (mut partial, mut sum_diff) = (0usize, 0.0f64);
    for &i in &points {
        for c in 0..3 {
            let mean = raw.iter().map(|f| f[i][c] as f64).sum::<f64>() / FRAMES as f64;
            let sigma2 = (mean * (1.0 - mean)).max(0.0) / 13.0;
            let bound = 5.0 * (sigma2 * (ema + 1.0 / FRAMES as f64)).sqrt() + 2e-3;
            let d = last[i][c] as f64 - mean;
            worst = worst.max(d.abs() / bound);
            if mean > 0.02 && mean < 0.98 {
                partial += 1;
                sum_diff += d;
            }
        }
    }
    assert!(
        partial > 1000,
        "the board has partial shadows to average: {partial}"
    );
    assert!(
        worst <= 1.0,
        "a point left the bound by {worst:.2} times it"
    );
    // No bias over the image: the history's mean equals the seeds' mean.
    let bias = sum_diff / partial as f64;
    assert!(
        bias.abs() < 0.005,
        "mean history - mean over seeds = {bias}"
    );

    // With the noise clamp (the kit's default, 2 standard deviations of 13 taps) the history
    // stays within that distance of each frame, so it keeps more of a frame's noise than the
    // plain blend; it must still average (its distance to the seeds' mean well under one
    // frame's) and stay unbiased.
    let (raw, clamped, _) = frames("cssm2", &scenes, BLEND, 2.0);
    let last = clamped.last().unwrap();
    let (mut history_sq, mut frame_sq, mut diff) = (0.0f64, 0.0f64, 0.0f64);
    let mut n = 0usize;
    for &i in &points {
        for c in 0..3 {
            let mean = raw.iter().map(|f| f[i][c] as f64).sum::<f64>() / FRAMES as f64;
            if mean > 0.02 && mean < 0.98 {
                let d = last[i][c] as f64 - mean;
                history_sq += d * d;
                diff += d;
                frame_sq += (raw.last().unwrap()[i][c] as f64 - mean).powi(2);
                n += 1;
            }
        }
    }
    let (history_rms, frame_rms) = ((history_sq / n as f64).sqrt(), (frame_sq / n as f64).sqrt());
    eprintln!(
        "noise clamp: history {history_rms:.4} from the seeds' mean, one frame {frame_rms:.4}"
    );
    assert!(
        history_rms < 0.6 * frame_rms,
        "the clamped history averages: {history_rms} against one frame's {frame_rms}"
    );
    assert!(
        (diff / n as f64).abs() < 0.005,
        "the clamped history is unbiased: {}",
        diff / n as f64
    );
}

#[test]
fn a_jump_of_the_shadows_leaves_no_ghost_off_the_new_edges_after_one_frame() {
    // The light turns 15 degrees at once after 4 frames and then stays: every shadow edge moves,
    // as it would under a moving occluder. The deep map is exact and noise-free, so each frame's
    // raw value is the truth the history must reach.
    let still = board();
    let turned = cssm::studies::temporal::orbited(&still, 15.0);
    let scenes: Vec<Scene> = (0..4)
        .map(|_| still.clone())
        .chain((0..8).map(|_| turned.clone()))
        .collect();
    // The neighbourhood clamp alone (kit 0.2.0's filter) first.
    let (raw, filtered, points) = frames("deep", &scenes, 0.1, 0.0);
    let moved = points
        .iter()
        .filter(|&&i| (raw[0][i] - raw[11][i]).abs().max_element() > 0.5)
        .count();
    assert!(
        moved > 100,
        "the jump moved shadow edges over {moved} points"
    );
    // Right after the jump the history still shows the old shadow (a ghost to remove)...
    let off = |f: usize, i: usize| (filtered[f][i] - raw[f][i]).abs().max_element();
    let ghosts = |f: usize| points.iter().filter(|&&i| off(f, i) > 0.05).count();
    assert!(
        ghosts(4) * 2 > moved,
        "the first frame after the jump: {} of {moved}",
        ghosts(4)
    );
    // ...but only on a new shadow edge: a point whose 3x3 neighbourhood's range in some channel
    // is wider than the ghost threshold, where the clamp cannot tell the old value from the new
    // and the blend alone takes 29 frames at weight 0.1 to bring a full step under 0.05.
    let w = still.image_size.0 as usize;
    let edge = |f: usize, i: usize| {
        let around = [
            i - w - 1,
            i - w,
            i - w + 1,
            i - 1,
            i,
            i + 1,
            i + w - 1,
            i + w,
            i + w + 1,
        ];
        let (lo, hi) = around.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &k| {
            let v = raw[f].get(k).copied().unwrap_or(raw[f][i]);
            (lo.min(v), hi.max(v))
        });
        // Any channel whose range is wider than the ghost threshold: the clamp cannot decide.
        (hi - lo).max_element() > 0.05
    };
    let trail = |f: usize| {
        points
            .iter()
            .filter(|&&i| i > w && off(f, i) > 0.05 && !edge(f, i))
            .count()
    };
    eprintln!(
        "{moved} points moved; {} ghosted 1 frame after the jump, {} after 8; off the new edges {} and {}",
        ghosts(4),
        ghosts(11),
        trail(4),
        trail(11)
    );
    // Off the new edges the clamp removes the old shadow at once.
    assert_eq!(
        trail(4),
        0,
        "1 frame after the jump, points away from any edge still ghost"
    );
    // On them nothing is slower than the blend: a full step has faded to 0.9^8 after 8 frames.
    let worst = points.iter().map(|&i| off(11, i)).fold(0.0f32, f32::max);
    assert!(
        worst <= 0.9f32.powi(8) + 0.01,
        "8 frames after the jump an edge is {worst} off"
    );

    // The noise clamp (the default) also bounds the history on the new edges: one frame after
    // the jump, a point is at most 2 standard deviations of 13 taps from the new value, where
    // the neighbourhood clamp alone let the old shadow through.
    let (_, clamped, _) = frames("deep", &scenes, 0.1, 2.0);
    let off_clamped = |f: usize, i: usize| (clamped[f][i] - raw[f][i]).abs().max_element();
    let ghosts_clamped = points.iter().filter(|&&i| off_clamped(4, i) > 0.3).count();
    let ghosts_plain = points.iter().filter(|&&i| off(4, i) > 0.3).count();
    eprintln!("off by more than 0.3 one frame after the jump: {ghosts_plain} without the noise clamp, {ghosts_clamped} with it");
    assert!(ghosts_plain > 50, "{ghosts_plain}");
    assert_eq!(
        ghosts_clamped, 0,
        "the noise clamp leaves no point 0.3 off the new value"
    );

    // The light-aware history (TEMPORAL_MAX_LAG, the default 0.5 filter radii): the shadows slid
    // by far more than a filter radius, so where a caster is in front the frame replaces the
    // history; the new edges' ghosts (what both clamps leave) go at once.
    let (_, aware, _) = frames_under("deep", &scenes, 0.1, 2.0, Some(0.5));
    let off_aware = |f: usize, i: usize| (aware[f][i] - raw[f][i]).abs().max_element();
    let ghosts_aware = points.iter().filter(|&&i| off_aware(4, i) > 0.05).count();
    let ghosts_noise = points.iter().filter(|&&i| off_clamped(4, i) > 0.05).count();
    let lit_now = points
        .iter()
        .filter(|&&i| off_aware(4, i) > 0.05 && raw[4][i].min_element() > 0.99)
        .count();
    let worst_aware = points
        .iter()
        .map(|&i| off_aware(4, i))
        .fold(0.0f32, f32::max);
    eprintln!("off by more than 0.05 one frame after the jump: {ghosts_noise} with the noise clamp, {ghosts_aware} light-aware ({lit_now} of them lit now), worst {worst_aware}");
    assert!(
        ghosts_aware * 2 < ghosts_noise,
        "light-aware: {ghosts_aware} ghosts against {ghosts_noise}"
    );
    // What is left is where no caster is in front now (newly lit: the slide cannot be measured
    // there), and the noise clamp bounds it: 2 standard deviations of 13 taps at its floor
    // (sqrt(0.25 / 13) / sqrt(13)), of which the blend keeps 0.9; 0.002 for the history's half
    // floats.
    assert_eq!(
        lit_now, ghosts_aware,
        "every ghost left is on a newly lit point"
    );
    let bound = 0.9 * 2.0 * (0.25f32 / 13.0 / 13.0).sqrt() + 0.002;
    assert!(
        worst_aware <= bound,
        "light-aware: a point {worst_aware} off, above {bound}"
    );
    // Before the jump the light is still: the motion is 0 and the history is the same.
    for f in 0..4 {
        assert_eq!(
            aware[f], clamped[f],
            "frame {f}: a still light changes nothing"
        );
    }
}

/// `--xi golden` (cssm2_xi_golden): each texel's decisions over consecutive frames are stratified,
/// so the mean over 16 frames sits closer to the exact value than with a fresh hash per frame.
#[test]
fn golden_rotation_of_xi_converges_faster_than_a_new_hash_per_frame() {
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    // Points of the board's partial regions (scenes/analytic/README.md) and their exact I / L.
    let mut points = Vec::new();
    let mut exact = Vec::new();
    for (x0, x1, t) in [
        (-8.5, -5.5, Vec3::new(0.1, 0.9, 0.1)),
        (-2.6, -1.4, Vec3::new(0.1, 0.9, 0.1)),
        (-0.6, 0.6, Vec3::new(0.08, 0.27, 0.09)),
        (1.4, 2.6, Vec3::new(0.8, 0.3, 0.9)),
        (5.5, 8.5, Vec3::splat(0.875)),
    ] {
        for k in 0..40 {
            let f = k as f32 / 39.0;
            points.push(Vec3::new(
                x0 + (x1 - x0) * f,
                0.0,
                -2.0 + 4.0 * ((k * 7) % 40) as f32 / 39.0,
            ));
            exact.push(t);
        }
    }
    let error = |xi: cssm::methods::XiMode| {
        let options = MethodOptions {
            shadow_map_size: scene.shadow_map_size,
            xi,
            ..Default::default()
        };
        let r = common::probe_scene(&ctx, &scene, "cssm2", &options, &points, 16);
        let sq: f32 = r
            .mean
            .iter()
            .zip(&exact)
            .map(|(m, e)| (*m - *e).length_squared())
            .sum();
        (sq / (3.0 * points.len() as f32)).sqrt()
    };
    let (shared, golden) = (
        error(cssm::methods::XiMode::Shared),
        error(cssm::methods::XiMode::Golden),
    );
    eprintln!("RMSE of the 16-frame mean: shared {shared:.4}, golden {golden:.4}");
    // A fresh hash per frame leaves binomial noise of about sqrt(p (1 - p) / (13 x 16)) per
    // point; the rotation's error falls as 1 / 16 per texel instead.
    assert!(
        golden < 0.7 * shared,
        "golden {golden} against shared {shared}"
    );
}
