//! `cssm stress`: the numerical-stability sweep behind docs/stability.md. Each cell is a small
//! generated scene (an opaque floor and box, a stack of translucent sheets) written to disk and
//! loaded like any other, so the sweep runs the real readers and passes. Per cell, at receivers
//! whose exact visibility is known (the CPU reference for the floor and the box; the closed-form
//! product of the sheets above for receivers on and under the stack):
//! - acne: the largest 1 - mean visibility at directly lit receivers (exact 1);
//! - leak: the largest mean visibility at receivers behind the opaque box (exact 0), under it at
//!   contact and in its shadow;
//! - stack error: the largest |mean - exact| at receivers on sheet k of the stack (which see
//!   exactly the sheets above) and under it, in standard errors of the mean (with the binomial
//!   floor of 13 taps);
//! - any NaN or infinity in the lookup's output.
//!
//! The sweep is one factor at a time around a base cell (CSSM2, Rgba16Float, 2048^2, light 60
//! degrees above the floor, 16 sheets 0.01 apart, the scene at the origin, extent 20).

pub mod cell;
pub mod sweep;

use std::path::Path;

use anyhow::{Context as _, Result};

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::receivers::probe::{self, ProbeOptions, ProbePoint};
use crate::reference::Reference;
use crate::scene;
use cell::{write_scene, Cell, Kind};

/// One row of the sweep.
#[derive(Debug, serde::Serialize)]
pub struct Row {
    pub sweep: String,
    pub value: String,
    pub algo: String,
    pub format: String,
    pub acne: f64,
    pub leak: f64,
    /// |mean - exact| in standard errors at receivers on the sheets (each sees the sheets above
    /// it) and on the floor under the stack; None where the method is not unbiased for coloured
    /// stacks.
    pub inside_stack_se: Option<f64>,
    pub under_stack_se: Option<f64>,
    pub non_finite: usize,
    /// The constant depth bias as a distance along the light (world units, through
    /// `Scene::light_depth_per_world`): the least spacing of sheets a receiver inside a stack
    /// can resolve.
    pub bias_world: f64,
    pub safe: bool,
    /// Why the cell could not run (an error is a result here: the envelope's edge).
    pub error: Option<String>,
}

/// Acne and leak within this, and the stack within 5 standard errors: "safe".
pub const ACNE_LEAK_LIMIT: f64 = 0.02;
pub const STACK_LIMIT_SE: f64 = 5.0;
/// Seeds per cell.
pub const SEEDS: u32 = 16;

/// Methods that are unbiased for the coloured stack (the others are checked for acne and leaks):
/// the method table's `unbiased` column.
fn unbiased(algo: &str) -> bool {
    methods::spec(algo).is_ok_and(|m| m.unbiased)
}

/// Runs one cell in `dir` (a scratch folder).
pub fn run_cell(ctx: &GpuContext, cell: &Cell, dir: &Path, sweep: &str, value: &str) -> Row {
    let mut row = Row {
        sweep: sweep.into(),
        value: value.into(),
        algo: cell.algo.into(),
        format: format!("{:?}", cell.format),
        acne: 0.0,
        leak: 0.0,
        inside_stack_se: None,
        under_stack_se: None,
        non_finite: 0,
        bias_world: 0.0,
        safe: false,
        error: None,
    };
    match measure(ctx, cell, dir, &mut row) {
        Ok(()) => {
            row.safe = row.non_finite == 0
                && row.acne <= ACNE_LEAK_LIMIT
                && row.leak <= ACNE_LEAK_LIMIT
                && row.inside_stack_se.is_none_or(|z| z <= STACK_LIMIT_SE)
                && row.under_stack_se.is_none_or(|z| z <= STACK_LIMIT_SE);
        }
        Err(e) => row.error = Some(format!("{e:#}")),
    }
    row
}

fn measure(ctx: &GpuContext, cell: &Cell, dir: &Path, row: &mut Row) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let receivers = write_scene(cell, dir)?;
    let scene = scene::config::load(&dir.join("stress.toml"))?;
    let gpu_scene = GpuScene::upload(ctx, &scene)?;
    let options = MethodOptions {
        shadow_map_size: cell.map,
        color_format: cell.format,
        ..Default::default()
    };
    let method = methods::create(cell.algo, ctx, &gpu_scene, &options)?;
    row.bias_world = bias_along_light(&scene, method.as_ref());
    let points: Vec<ProbePoint> = receivers.iter().map(|r| r.point).collect();
    let result = probe::probe(
        ctx,
        &scene,
        &gpu_scene,
        method.as_ref(),
        &points,
        &ProbeOptions {
            seeds: SEEDS,
            ..Default::default()
        },
    )?;
    let reference = Reference::new(&scene);
    let (mut inside, mut under): (Option<f64>, Option<f64>) = (None, None);
    for (i, r) in receivers.iter().enumerate() {
        let mean = result.mean[i];
        if !mean.is_finite() || !result.std_dev[i].is_finite() {
            row.non_finite += 1;
            continue;
        }
        let exact = r
            .exact
            .unwrap_or_else(|| reference.visibility(r.point.position));
        match r.kind {
            Kind::Lit if exact.min_element() > 0.999 => {
                row.acne = row.acne.max((1.0 - mean.min_element()) as f64);
            }
            Kind::Blocked if exact.max_element() < 0.001 => {
                row.leak = row.leak.max(mean.max_element() as f64);
            }
            Kind::InsideStack | Kind::UnderStack if unbiased(cell.algo) => {
                let se = result.std_error(i);
                let slot = if r.kind == Kind::InsideStack {
                    &mut inside
                } else {
                    &mut under
                };
                for c in 0..3 {
                    let p = exact[c].clamp(0.0, 1.0) as f64;
                    let floor = (p * (1.0 - p) / (13.0 * SEEDS as f64)).sqrt();
                    let z =
                        ((mean[c] - exact[c]).abs() as f64) / (se[c] as f64).max(floor).max(1e-4);
                    *slot = Some(slot.unwrap_or(0.0).max(z));
                }
            }
            _ => {}
        }
    }
    row.inside_stack_se = inside;
    row.under_stack_se = under;
    Ok(())
}

/// The method's constant bias in world units along the light.
fn bias_along_light(scene: &scene::Scene, method: &dyn methods::ShadowMethod) -> f64 {
    let per_world = scene.light_depth_per_world() as f64;
    scene.depth_bias(methods::default_depth_bias(method)) as f64 / per_world.max(1e-30)
}

fn se(z: Option<f64>) -> String {
    z.map(|z| format!("{z:.1}")).unwrap_or_else(|| "-".into())
}

/// The rows as the markdown table of docs/stability.md.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::from(
        "| sweep | value | method | format | acne | leak | inside the stack (SE) | under the stack (SE) | NaN/inf | bias (world) | safe |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let format = match r.algo.as_str() {
            "cssm2" => r.format.clone(),
            _ => "-".into(),
        };
        if let Some(e) = &r.error {
            out.push_str(&format!(
                "| {} | {} | {} | {format} | - | - | - | - | - | - | no: {} |\n",
                r.sweep,
                r.value,
                r.algo,
                e.lines().next().unwrap_or("").replace('|', "/")
            ));
            continue;
        }
        out.push_str(&format!(
            "| {} | {} | {} | {format} | {:.4} | {:.4} | {} | {} | {} | {:.1e} | {} |\n",
            r.sweep,
            r.value,
            r.algo,
            r.acne,
            r.leak,
            se(r.inside_stack_se),
            se(r.under_stack_se),
            r.non_finite,
            r.bias_world,
            if r.safe { "yes" } else { "**no**" }
        ));
    }
    out
}
