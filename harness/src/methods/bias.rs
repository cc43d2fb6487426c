//! The constant depth bias policy: what each method's stored depth rounds by decides the bias
//! its receivers get (the receiver plane handles slopes; docs/stability.md).

/// One step of a 32-bit float depth near 1 (Depth32Float, Rgba32Float).
pub const FLOAT32_DEPTH_STEP: f32 = 1.0 / 16_777_216.0;

/// `default_depth_bias` for a method whose stored depths round by `step`.
pub fn depth_bias_for_step(step: f32) -> f32 {
    (2.0 * step).max(1.0 / 65_536.0)
}
