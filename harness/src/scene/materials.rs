//! The material conventions real exporters write, turned into eq. 1's t and alpha. One function
//! per rule; docs/materials.md lists them with their tests.
//!
//! - Transmission (t): `illum` 4, 6, 7 or 9 with `Tf` transmits t = Tf. `Tf` with no `illum`
//!   line transmits when it is not white (hand-written files). `Tf 1 1 1` with a
//!   non-transmitting `illum` (0-3, 5, 8, 10) is the 3ds Max / Maya export default: opaque.
//!   A non-white `Tf` under a non-transmitting `illum` is ambiguous: opaque, with a warning.
//! - Coverage (alpha): `d`; `1 - Tr` where `d` is absent; when both are given and disagree, `d`
//!   wins with a warning. `map_d` multiplies it (a scalar: see texture.rs); without `map_d`, an
//!   albedo texture whose alpha varies carries the cut-out.
//! - Scene files override what an exporter got wrong: `[materials."name"]` with `transmission`,
//!   `alpha`, `opaque = true`.

use std::path::Path;

use anyhow::Result;
use glam::Vec3;

use super::caster_class::CasterClass;
use super::mtl::{MtlRecord, TextureRef};
use super::texture_cache::{TextureCache, TextureUse};
use super::Material;

/// `illum` models that transmit light (MTL spec: 4, 6, 7, 9 are the glass / refraction models).
pub const TRANSMITTING_ILLUM: [u32; 4] = [4, 6, 7, 9];

/// How a material casts, for the load summary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MaterialClass {
    Opaque,
    /// Partial coverage only (alpha < 1 or a coverage texture): screens, cut-out foliage.
    Coverage,
    /// Transmission only: glass, gels.
    Transmissive,
    Both,
}

impl MaterialClass {
    pub fn label(self) -> &'static str {
        match self {
            MaterialClass::Opaque => "opaque",
            MaterialClass::Coverage => "coverage/alpha-tested",
            MaterialClass::Transmissive => "transmissive",
            MaterialClass::Both => "coverage + transmissive",
        }
    }
}

/// t from `Tf` and `illum`, with a warning for the ambiguous case.
pub fn transmission(m: &MtlRecord, warnings: &mut Vec<String>) -> Vec3 {
    let Some(tf) = m.tf else { return Vec3::ZERO };
    let t = Vec3::from(tf.value);
    let white = t.min_element() >= 1.0;
    match m.illum.map(|i| i.value) {
        Some(illum) if TRANSMITTING_ILLUM.contains(&illum) => t,
        Some(illum) if !white => {
            warnings.push(format!(
                "{}:{}: material {:?}: `Tf {} {} {}` ignored because `illum {illum}` does not transmit (opaque); \
                 set `[materials.{:?}] transmission` in the scene file if it is glass",
                m.file.display(),
                tf.line,
                m.name,
                t.x,
                t.y,
                t.z,
                m.name
            ));
            Vec3::ZERO
        }
        Some(_) => Vec3::ZERO,
        None if white => {
            warnings.push(format!(
                "{}:{}: material {:?}: `Tf 1 1 1` with no `illum` line read as the exporter default (opaque); \
                 give `illum 4` (or `[materials.{:?}] transmission`) for clear glass",
                m.file.display(),
                tf.line,
                m.name,
                m.name
            ));
            Vec3::ZERO
        }
        None => t,
    }
}

/// alpha from `d` and `Tr`, with a warning where they disagree.
pub fn alpha(m: &MtlRecord, warnings: &mut Vec<String>) -> f32 {
    match (m.d, m.tr) {
        (Some(d), Some(tr)) => {
            if (1.0 - tr.value - d.value).abs() > 1e-3 {
                warnings.push(format!(
                    "{}:{}: material {:?}: `d {}` and `Tr {}` disagree (Tr should be 1 - d); using d",
                    m.file.display(),
                    tr.line,
                    m.name,
                    d.value,
                    tr.value
                ));
            }
            d.value
        }
        (Some(d), None) => d.value,
        (None, Some(tr)) => 1.0 - tr.value,
        (None, None) => 1.0,
    }
}

/// A texture statement's uv transform in the kit's texture space (v down): OBJ's uv' = uv s + o
/// with v up becomes (u s_u + o_u, v s_v + 1 - s_v - o_v).
pub fn uv_transform(t: &TextureRef) -> [f32; 4] {
    let ([su, sv], [ou, ov]) = (t.scale, t.offset);
    [su, sv, ou, 1.0 - sv - ov]
}

pub const IDENTITY_UV: [f32; 4] = [1.0, 1.0, 0.0, 0.0];

/// Builds the material of one MTL record: conventions, then its textures from `textures`.
pub fn resolve(
    m: &MtlRecord,
    textures: &TextureCache,
    warnings: &mut Vec<String>,
) -> Result<Material> {
    let t = match &m.tf_spectral {
        Some(samples) => Vec3::from(super::spectrum::band_means(samples)),
        None => transmission(m, warnings),
    };
    let alpha = alpha(m, warnings);
    for tex in [&m.map_kd, &m.map_d].into_iter().flatten() {
        if let Some(note) = &tex.relocated {
            warnings.push(format!("material {:?}: {note}", m.name));
        }
    }
    let (alpha_map, coverage_transform) = match (&m.map_d, &m.map_kd) {
        (Some(t), _) => (
            Some(textures.texture(&t.path, TextureUse::Mask(t.channel))),
            uv_transform(t),
        ),
        // No map_d: an albedo whose alpha varies is the cut-out (foliage cards, glTF exports).
        (None, Some(t)) if textures.file(&t.path).has_varying_alpha() => (
            Some(textures.texture(&t.path, TextureUse::AlbedoAlpha)),
            uv_transform(t),
        ),
        _ => (None, IDENTITY_UV),
    };
    let albedo_map = m
        .map_kd
        .as_ref()
        .map(|t| textures.texture(&t.path, TextureUse::Color));
    let clamps: Vec<bool> = [&m.map_kd, &m.map_d]
        .into_iter()
        .flatten()
        .map(|t| t.clamp)
        .collect();
    if clamps.iter().any(|&c| c) && !clamps.iter().all(|&c| c) {
        warnings.push(format!(
            "{}: material {:?}: `-clamp on` on one of its textures only; both are sampled with repeat",
            m.at(),
            m.name
        ));
    }
    Ok(Material {
        name: m.name.clone(),
        albedo: m.kd.map(Vec3::from).unwrap_or(Vec3::splat(0.8)),
        albedo_transform: m.map_kd.as_ref().map(uv_transform).unwrap_or(IDENTITY_UV),
        albedo_map,
        specular: m.ks.map(Vec3::from).unwrap_or(Vec3::ZERO),
        shininess: m.ns.unwrap_or(10.0),
        transmission: t,
        alpha,
        alpha_map,
        // MTL has no transmission texture.
        transmission_map: None,
        coverage_transform,
        clamp: !clamps.is_empty() && clamps.iter().all(|&c| c),
        spectral_transmission: m.tf_spectral.clone(),
        footprint_class: None,
        forced_class: None,
    })
}

/// What `resolve_all` makes of a file's records.
pub struct Resolved {
    pub materials: Vec<Material>,
    /// In file order.
    pub warnings: Vec<String>,
    pub files_decoded: usize,
    pub textures_built: usize,
}

/// Resolves every record, each texture file decoded once and each texture built once on all
/// cores (`TextureCache`; decoding dominates loads of real models), shared by the materials
/// that name it.
pub fn resolve_all(records: &[MtlRecord]) -> Result<Resolved> {
    let textures = TextureCache::build(records)?;
    let mut warnings = Vec::new();
    let materials = records
        .iter()
        .map(|r| resolve(r, &textures, &mut warnings))
        .collect::<Result<Vec<_>>>()?;
    let (files_decoded, textures_built) = textures.counts();
    Ok(Resolved {
        materials,
        warnings,
        files_decoded,
        textures_built,
    })
}

/// A scene file's `[materials."name"]` correction.
#[derive(Clone, Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialOverride {
    pub transmission: Option<[f32; 3]>,
    pub alpha: Option<f32>,
    #[serde(default)]
    pub opaque: bool,
    /// Forces the per-material plan's class (caster_class.rs).
    pub class: Option<CasterClass>,
}

/// Applies an override; `scene` names the scene file for errors.
pub fn apply_override(
    material: &mut Material,
    o: &MaterialOverride,
    scene: &Path,
) -> anyhow::Result<()> {
    let unit = |what: &str, v: f32| -> anyhow::Result<f32> {
        if !(0.0..=1.0).contains(&v) {
            anyhow::bail!(
                "{}: `materials.{:?}.{what}` = {v} must lie in [0, 1]",
                scene.display(),
                material.name
            );
        }
        Ok(v)
    };
    if o.opaque {
        if o.transmission.is_some() || o.alpha.is_some() {
            anyhow::bail!(
                "{}: `materials.{:?}`: `opaque = true` cannot go with `transmission` or `alpha`",
                scene.display(),
                material.name
            );
        }
        material.transmission = Vec3::ZERO;
        material.spectral_transmission = None;
        material.alpha = 1.0;
        material.alpha_map = None;
        material.transmission_map = None;
    }
    if let Some(t) = o.transmission {
        for v in t {
            unit("transmission", v)?;
        }
        // One t for the whole material: a texture's t is replaced too.
        material.transmission = Vec3::from(t);
        material.transmission_map = None;
        material.spectral_transmission = None;
    }
    if let Some(a) = o.alpha {
        material.alpha = unit("alpha", a)?;
    }
    if let Some(class) = o.class {
        if class == CasterClass::Opaque && (o.transmission.is_some() || o.alpha.is_some()) {
            anyhow::bail!(
                "{}: `materials.{:?}`: `class = \"opaque\"` cannot go with `transmission` or `alpha`",
                scene.display(),
                material.name
            );
        }
        material.forced_class = Some(class);
    }
    Ok(())
}

/// The load's one summary line: materials by class.
pub fn summary(materials: &[Material]) -> String {
    let mut counts = std::collections::BTreeMap::new();
    for m in materials {
        *counts.entry(m.class()).or_insert(0usize) += 1;
    }
    let parts: Vec<String> = counts
        .iter()
        .map(|(class, n)| format!("{n} {}", class.label()))
        .collect();
    let (textures, bytes) = textures(materials);
    format!(
        "{} materials: {}; casters: {}; {textures} texture(s), {:.1} MiB with mips",
        materials.len(),
        parts.join(", "),
        super::classify::summary(materials),
        bytes as f64 / (1024.0 * 1024.0)
    )
}

/// The distinct textures the materials share (each counted once however many name it) and
/// their bytes with every mip level: what the GPU holds for them.
pub fn textures(materials: &[Material]) -> (usize, usize) {
    let mut seen = std::collections::HashSet::new();
    let mut bytes = 0;
    for t in materials
        .iter()
        .flat_map(|m| {
            [
                m.albedo_map.as_ref(),
                m.alpha_map.as_ref(),
                m.transmission_map.as_ref().map(|t| &t.texture),
            ]
        })
        .flatten()
    {
        if seen.insert(std::sync::Arc::as_ptr(t)) {
            bytes += t.levels.iter().map(Vec::len).sum::<usize>();
        }
    }
    (seen.len(), bytes)
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            albedo: Vec3::splat(0.8),
            albedo_map: None,
            albedo_transform: IDENTITY_UV,
            specular: Vec3::ZERO,
            shininess: 10.0,
            transmission: Vec3::ZERO,
            alpha: 1.0,
            alpha_map: None,
            transmission_map: None,
            coverage_transform: IDENTITY_UV,
            clamp: false,
            spectral_transmission: None,
            footprint_class: None,
            forced_class: None,
        }
    }
}

impl Material {
    /// Everything that lets any light through is translucent (the camera's translucent
    /// receivers); which shadow pass casts it is `caster_class`.
    pub fn is_translucent(&self) -> bool {
        self.class() != MaterialClass::Opaque
    }

    /// The per-material plan (caster_class.rs): a forced class, else opaque, cut-out (binary
    /// coverage where sampled) or stochastic.
    pub fn caster_class(&self) -> CasterClass {
        match self.forced_class {
            Some(forced) => forced,
            None if !self.is_translucent() => CasterClass::Opaque,
            None => self.footprint_class.unwrap_or(CasterClass::Stochastic),
        }
    }

    pub fn class(&self) -> MaterialClass {
        use MaterialClass as C;
        let coverage = self.alpha < 1.0 || self.alpha_map.is_some();
        let transmits = self.transmission.max_element() > 0.0;
        match (coverage, transmits) {
            (false, false) => C::Opaque,
            (true, false) => C::Coverage,
            (false, true) => C::Transmissive,
            (true, true) => C::Both,
        }
    }

    /// The material's mean t: `transmission`, or with a transmission map, times the map's
    /// coverage-weighted mean.
    pub fn mean_transmission(&self) -> Vec3 {
        match &self.transmission_map {
            Some(map) => self.transmission * map.mean,
            None => self.transmission,
        }
    }

    /// t at sample `i` of `count` wavelengths (CSSM1, wgsl/cssm1_lookup.wgsl's sampling): the
    /// spectral samples interpolated linearly at that wavelength (clamped at the ends), or for RGB
    /// materials the t of the wavelength's band (the box rule).
    pub fn transmission_at(&self, i: u32, count: u32) -> f32 {
        let nm = super::spectrum::wavelength_nm(i, count);
        match &self.spectral_transmission {
            Some(samples) => super::spectrum::sample(samples, nm),
            None => self.transmission[super::spectrum::band(nm)],
        }
    }
}
