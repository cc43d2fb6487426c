//! The options that select a method's form (`--format`, `--filter`, `--xi`, ...), as the enums
//! the CLI parses directly (clap `ValueEnum`) and the kit's `override` constants take.

/// Options that select a method's variant.
#[derive(Clone, Debug)]
pub struct MethodOptions {
    pub shadow_map_size: u32,
    /// CSSM2 colour-target format.
    pub color_format: wgpu::TextureFormat,
    /// CSSM1 wavelength count (3 to cssm1::MAX_WAVELENGTHS).
    pub wavelengths: u32,
    /// Williams 78: leave translucent casters out (by default they cast opaque shadows).
    pub wil78_ignore_translucent: bool,
    /// CSSM2: how the opaque depth reaches the colour target.
    pub cssm2_copy: Cssm2Copy,
    /// CSSM2's lookup filter (`CSSM2_FILTER` of cssm2_lookup.wgsl): the paper's single taps or
    /// bilinear taps.
    pub filter: Cssm2Filter,
    /// CSSM2's xi (`CSSM2_XI` of cssm2_translucent.wgsl): independent per channel or shared.
    pub xi: XiMode,
    /// How eq. 4 reads s (`CSSM_JITTER` of shadow_jitter.wgsl).
    pub jitter: JitterReading,
    /// The deep shadow map's fragment budget in list nodes (`--deep-budget`); None: 4 per texel
    /// within the device's storage-binding limit.
    pub deep_budget: Option<u64>,
    /// `--algo auto`'s memory budget for the deep map in bytes (`--memory-budget`); None: half
    /// of the device's storage-binding limit.
    pub memory_budget: Option<u64>,
    /// Run the planner's shortcuts (`plan`): passes the scene does not need are skipped, casters
    /// outside the light's frustum are not drawn, a scene without translucent casters takes the
    /// Williams path. False (`--no-plan`): the full pipeline, for comparison.
    pub plan: bool,
    /// The cut-out casters' alpha test (`CUTOUT_TEST` of cutout_depth.wgsl).
    pub cutout_test: CutoutTest,
    /// CSSM2's lookup skips to 9-tap PCF where no stochastic caster covers a tile
    /// (`--tiles`; cssm2_tiles.wgsl); 0: every lookup takes the 13 taps.
    pub tile_texels: u32,
    /// CSSM2's tap pattern scale (`CSSM2_TAP_SCALE` of cssm2_lookup.wgsl; 1: the paper's), in
    /// (0, MAX_TAP_SCALE].
    pub tap_scale: f32,
}

/// CSSM2's colour-target formats (`--format`): the formats with MIN blending that hold a depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorFormat {
    #[value(name = "rgba16float")]
    Rgba16Float,
    #[value(name = "rgb10a2unorm")]
    Rgb10a2Unorm,
    /// Needs the `float32-blendable` feature.
    #[value(name = "rgba32float")]
    Rgba32Float,
}

impl ColorFormat {
    pub fn texture_format(self) -> wgpu::TextureFormat {
        match self {
            ColorFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
            ColorFormat::Rgb10a2Unorm => wgpu::TextureFormat::Rgb10a2Unorm,
            ColorFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        }
    }
}

/// CSSM2's lookup taps: the paper's 13 single texels, or 13 bilinear taps of 4 texels each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Cssm2Filter {
    Single = 0,
    Bilinear = 1,
}

/// CSSM2's random decisions: one xi per channel (the paper), or one shared by the three (the
/// default: the same error, less hue noise on every sample scene, docs/accuracy.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum XiMode {
    Independent = 0,
    Shared = 1,
    /// One shared xi stratified over texels per caster surface (R2 dither, rotated per surface).
    Stratified = 2,
    /// One shared xi per texel rotated each frame by the golden ratio (the seed is the frame):
    /// for accumulation over frames.
    Golden = 3,
    /// One shared xi from a spatiotemporal blue-noise mask over map texels and frames, shifted
    /// per surface (wgsl/stbn_mask.wgsl; the seed is the frame): for accumulation over frames.
    Stbn = 4,
}

/// Eq. 4's numerator: s in texels (the kit's reading), in texture coordinates, or no jitter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum JitterReading {
    Texels = 0,
    #[value(name = "uv")]
    TextureCoordinates = 1,
    #[value(name = "none")]
    Off = 2,
}

/// CSSM2 steps 5-6: copy the opaque depth into the colour target with a full-screen pass, or
/// have the opaque pass write it there directly (cssm2_opaque_color.wgsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Cssm2Copy {
    /// The paper's full-screen copy pass.
    Pass,
    /// The opaque pass writes the colour target itself (the default, measured faster).
    Direct,
}

/// `--tiles`'s default: off, measured slower than the 13 taps on lavapipe, which runs both sides
/// of a branch (docs/results.md, "Game-style content").
pub const DEFAULT_TILE_TEXELS: u32 = 0;

/// What the cut-out casters' alpha test reads (`--cutout-test`; docs/materials.md measures them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CutoutTest {
    /// Level 0 of the coverage texture against 0.5 (the default).
    #[value(name = "level0")]
    Level0 = 0,
    /// The sampler's mip level against 0.5 (engines' usual alpha test).
    Mip = 1,
    /// The mip level's coverage against a hash (hashed alpha testing).
    Hashed = 2,
    /// Level 0 against 0.5 where the shadow map is at least as fine as the texture, hashed
    /// where it is coarser.
    Footprint = 3,
}

/// The widest tap pattern `--tap-scale` takes: 4 puts the outer taps 28 texels out.
pub const MAX_TAP_SCALE: f32 = 4.0;

impl Default for MethodOptions {
    fn default() -> Self {
        Self {
            shadow_map_size: 1024,
            color_format: wgpu::TextureFormat::Rgba16Float,
            wavelengths: 3,
            wil78_ignore_translucent: false,
            cssm2_copy: Cssm2Copy::Direct,
            filter: Cssm2Filter::Single,
            xi: XiMode::Shared,
            jitter: JitterReading::Texels,
            deep_budget: None,
            memory_budget: None,
            plan: true,
            cutout_test: CutoutTest::Level0,
            tile_texels: DEFAULT_TILE_TEXELS,
            tap_scale: 1.0,
        }
    }
}
