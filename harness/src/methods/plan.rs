//! The planner's decision for one method and scene: which passes run, what was skipped.

use super::options::MethodOptions;
use crate::gpu::scene::GpuScene;

/// The planner's decision for one method and scene (`MethodOptions::plan`).
#[derive(Clone, Debug)]
pub struct Plan {
    /// False: the full pipeline (`--no-plan`).
    pub enabled: bool,
    /// One line for reports: the passes that run and what was skipped.
    pub summary: String,
}

impl Plan {
    /// The plan of a method that runs `passes` on `scene` (the names of the passes that will run).
    pub fn new(options: &MethodOptions, scene: &GpuScene, name: &str, passes: &[&str]) -> Self {
        let summary = if options.plan {
            let mut s = format!("{name}: {}", passes.join(", "));
            if !scene.has_opaque() {
                s.push_str("; no opaque casters: no depth pass");
            }
            if scene.particles.is_empty() {
                s.push_str("; no particle passes");
            }
            s.push_str("; casters outside the light's frustum culled");
            s
        } else {
            format!("{name}: full pipeline (--no-plan): {}", passes.join(", "))
        };
        Self {
            enabled: options.plan,
            summary,
        }
    }
}
