//! The per-material plan: every material is classified by the rho it can produce
//! where it is sampled, the level-0 texels its triangles' UVs cover, not the whole texture.
//!
//! - opaque: no light through (rho = 1 everywhere; also a coverage texture that is 255 at every
//!   covered texel, e.g. the solid tile of a cut-out atlas);
//! - cut-out: rho is 0 or 1 at every covered texel (binary coverage, no transmission): an opaque
//!   caster with an alpha test (wgsl/cutout_depth.wgsl) in every method's opaque pass: a depth
//!   write, no blend, and no noise wherever the map resolves the texture;
//! - stochastic: some fractional rho (transmission, a scalar alpha below 1, or one coverage
//!   texel strictly between 0 and 255 in the footprint): the translucent passes.
//!
//! A scene file's `[materials."name"] class = "opaque" | "cutout" | "stochastic"` overrides it.
//! The classification is classify.rs.

/// How the shadow passes treat a material's casters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CasterClass {
    Opaque,
    Cutout,
    Stochastic,
}

impl CasterClass {
    pub fn label(self) -> &'static str {
        match self {
            CasterClass::Opaque => "opaque",
            CasterClass::Cutout => "cut-out",
            CasterClass::Stochastic => "stochastic",
        }
    }
}
