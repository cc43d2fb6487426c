//! The analytic board (scenes/analytic): its regions, probe points and what each method predicts
//! there, including each baseline's known errors (paper sec. 2 and 4).

use glam::Vec3;

pub const GREEN: Vec3 = Vec3::new(0.1, 0.9, 0.1);
pub const MAGENTA: Vec3 = Vec3::new(0.8, 0.3, 0.9);
pub const BLUE: Vec3 = Vec3::new(0.2, 0.3, 0.9);
/// The screen: 1 - (1 - 0.5) * 0.25.
pub const SCREEN: f32 = 0.875;

/// Five points per region, each at least 0.6 m (15 texels of the 512 map) inside it, so every
/// tap of every filter (CSSM2: 7 texels + 2 of jitter; PCF: 2 texels + bilinear) stays inside.
pub fn region(x0: f32, x1: f32, y: f32, z0: f32, z1: f32) -> Vec<Vec3> {
    let (xm, zm) = ((x0 + x1) / 2.0, (z0 + z1) / 2.0);
    vec![
        Vec3::new(xm, y, zm),
        Vec3::new(x0 + 0.6, y, z0 + 0.6),
        Vec3::new(x1 - 0.6, y, z0 + 0.6),
        Vec3::new(x0 + 0.6, y, z1 - 0.6),
        Vec3::new(x1 - 0.6, y, z1 - 0.6),
    ]
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    FloorUnderGreen,
    FloorUnderLowerOnly,
    FloorUnderBoth,
    FloorUnderUpperOnly,
    FloorUnderScreen,
    FloorUnderBox,
    OpenFloor,
    GreenPaneFace,
    LowerPaneUnderUpper,
    UpperPaneOverLower,
    BoxTop,
}

pub const REGIONS: [Region; 11] = [
    Region::FloorUnderGreen,
    Region::FloorUnderLowerOnly,
    Region::FloorUnderBoth,
    Region::FloorUnderUpperOnly,
    Region::FloorUnderScreen,
    Region::FloorUnderBox,
    Region::OpenFloor,
    Region::GreenPaneFace,
    Region::LowerPaneUnderUpper,
    Region::UpperPaneOverLower,
    Region::BoxTop,
];

impl Region {
    pub fn points(self) -> Vec<Vec3> {
        match self {
            Region::FloorUnderGreen => region(-9.0, -5.0, 0.0, -3.0, 3.0),
            Region::FloorUnderLowerOnly => region(-3.0, -1.0, 0.0, -3.0, 3.0),
            Region::FloorUnderBoth => region(-1.0, 1.0, 0.0, -3.0, 3.0),
            Region::FloorUnderUpperOnly => region(1.0, 3.0, 0.0, -3.0, 3.0),
            Region::FloorUnderScreen => region(5.0, 9.0, 0.0, -3.0, 3.0),
            Region::FloorUnderBox => region(-2.0, 2.0, 0.0, 5.0, 9.0),
            Region::OpenFloor => region(-8.0, 8.0, 0.0, -6.0, -4.0),
            Region::GreenPaneFace => region(-9.0, -5.0, 2.0, -3.0, 3.0),
            Region::LowerPaneUnderUpper => region(-1.0, 1.0, 2.0, -3.0, 3.0),
            Region::UpperPaneOverLower => region(-1.0, 1.0, 3.5, -3.0, 3.0),
            Region::BoxTop => region(-2.0, 2.0, 2.5, 5.0, 9.0),
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Region::FloorUnderGreen => "floor under the green pane gets t (Figure 1b)",
            Region::FloorUnderLowerOnly => "floor under the lower pane alone",
            Region::FloorUnderBoth => "floor under both panes gets the product (Figure 1d)",
            Region::FloorUnderUpperOnly => "floor under the upper pane alone",
            Region::FloorUnderScreen => "floor under the screen: 1 - (1 - 0.5) * 0.25",
            Region::FloorUnderBox => "floor under the opaque box is black",
            Region::OpenFloor => "open floor is lit",
            Region::GreenPaneFace => "the pane's lit face is not shadowed by itself (Figure 1a)",
            Region::LowerPaneUnderUpper => "the lower pane receives the upper pane's colour only",
            Region::UpperPaneOverLower => "the upper pane is lit",
            Region::BoxTop => "the box's top is lit (a transmitter hides below the box)",
        }
    }

    /// The exact visibility I / L.
    pub fn exact(self) -> Vec3 {
        match self {
            Region::FloorUnderGreen | Region::FloorUnderLowerOnly => GREEN,
            Region::FloorUnderBoth => GREEN * MAGENTA,
            Region::FloorUnderUpperOnly | Region::LowerPaneUnderUpper => MAGENTA,
            Region::FloorUnderScreen => Vec3::splat(SCREEN),
            Region::FloorUnderBox => Vec3::ZERO,
            Region::OpenFloor
            | Region::GreenPaneFace
            | Region::UpperPaneOverLower
            | Region::BoxTop => Vec3::ONE,
        }
    }

    /// What Williams 78 gives: translucent casters block like opaque ones (or, ignored, not at all).
    pub fn wil78(self, ignore_translucent: bool) -> Vec3 {
        let under_translucent = matches!(
            self,
            Region::FloorUnderGreen
                | Region::FloorUnderLowerOnly
                | Region::FloorUnderBoth
                | Region::FloorUnderUpperOnly
                | Region::FloorUnderScreen
                | Region::LowerPaneUnderUpper
        );
        match (under_translucent, ignore_translucent) {
            (true, false) => Vec3::ZERO,
            (true, true) => Vec3::ONE,
            _ => self.exact(),
        }
    }

    /// End10: eq. 1 with t reduced to its mean, the same in every channel.
    pub fn end10(self) -> Vec3 {
        let mono = |t: Vec3| (t.x + t.y + t.z) / 3.0;
        Vec3::splat(match self {
            Region::FloorUnderGreen | Region::FloorUnderLowerOnly => mono(GREEN),
            Region::FloorUnderBoth => mono(GREEN) * mono(MAGENTA),
            Region::FloorUnderUpperOnly | Region::LowerPaneUnderUpper => mono(MAGENTA),
            _ => self.exact().x,
        })
    }

    /// Gos04: the product of every transmitter along the light ray, wherever it is.
    pub fn gos04(self) -> Vec3 {
        match self {
            Region::GreenPaneFace => GREEN,
            Region::LowerPaneUnderUpper | Region::UpperPaneOverLower => GREEN * MAGENTA,
            Region::BoxTop => BLUE,
            _ => self.exact(),
        }
    }

    /// Fil09: the product of the transmitters nearer the light than the opaque depth.
    pub fn fil09(self) -> Vec3 {
        match self {
            Region::BoxTop => Vec3::ONE,
            _ => self.gos04(),
        }
    }
}

/// All probe points of all regions, and the region of each.
pub fn all_points() -> (Vec<Vec3>, Vec<Region>) {
    let mut points = Vec::new();
    let mut regions = Vec::new();
    for r in REGIONS {
        for p in r.points() {
            points.push(p);
            regions.push(r);
        }
    }
    (points, regions)
}
