//! The planner's Williams path: a scene without stochastic casters needs no stochastic map,
//! so any method runs as a Williams shadow map under its own name.

use anyhow::Result;

use super::plan::Plan;
use super::renamed::Renamed;
use super::shadow_method::ShadowMethod;

/// `inner` (the Williams method) under `name`: what the planner runs for a method on a scene
/// without translucent casters.
pub fn planned(name: &'static str, inner: Box<dyn ShadowMethod>) -> Result<Box<dyn ShadowMethod>> {
    // No translucent casters: no stochastic map is needed, so every method reduces to a
    // Williams shadow map filtered by hardware PCF (the 13-tap filter only averages stochastic
    // noise, which such a map has none of). It keeps its own name in reports.
    Ok(Box::new(Renamed {
        name,
        inner,
        why: "the Williams path".into(),
        plan: Some(Plan {
            enabled: true,
            summary: format!(
                "{name}: no stochastic casters (opaque and cut-out only): the Williams path (one depth pass, 9-tap hardware PCF); casters outside the light's frustum culled"
            ),
        }),
        choice: None,
    }))
}
