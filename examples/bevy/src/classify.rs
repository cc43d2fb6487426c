//! Which `StandardMaterial`s the kit casts, and with which transmission t and coverage alpha
//! (the paper's eq. 1: a photon crossing the surface is stopped with probability (1 - t) alpha).
//!
//! One table, [`RULES`], tried in order; the kit's glTF mapping (docs/materials.md, "glTF
//! materials") read on the fields Bevy's glTF loader fills (bevy_pbr 0.19.1 src/gltf.rs,
//! `standard_material_from_gltf_material`): `KHR_materials_transmission` is
//! `specular_transmission`, `KHR_materials_volume` is `thickness`, `attenuation_color` and
//! `attenuation_distance`, glTF `BLEND` is `AlphaMode::Blend`, `MASK` is `AlphaMode::Mask`.
//! Opaque surfaces and cut-outs stay in Bevy's own shadow pass, which already casts them
//! exactly (its prepass alpha-tests a `Mask` material per texel).

use bevy::prelude::*;

/// What casts a material's shadow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CasterClass {
    /// Nothing: it adds light and blocks none (Bevy's shadow pass would cast it black).
    None,
    /// Bevy's own shadow pass (opaque surfaces, cut-outs): the kit leaves it alone.
    Bevy,
    /// The kit's stochastic caster pass, with t (linear RGB) and coverage at the material's
    /// factors (the caster pass reads no texture yet: a textured material casts its factors).
    Kit { t: Vec3, alpha: f32 },
}

/// A row of the mapping.
#[derive(Clone, Copy, Debug)]
pub struct Rule {
    pub name: &'static str,
    pub when: &'static str,
    pub t: &'static str,
    pub alpha: &'static str,
}

/// The mapping, in the order its rows are tried (docs/engines.md prints it).
pub const RULES: [Rule; 9] = [
    Rule {
        name: "add",
        when: "`AlphaMode::Add` (adds light, blocks none)",
        t: "-",
        alpha: "- (casts nothing)",
    },
    Rule {
        name: "override",
        when: "a `CssmCaster` with `transmission: Some(c)` (with `None`: the rows below, and `blend`'s where they give Bevy's pass)",
        t: "c.rgb",
        alpha: "c.a",
    },
    Rule {
        name: "volume",
        when: "`specular_transmission` + `diffuse_transmission` > 0 and `thickness` > 0 (`KHR_materials_volume`)",
        t: "per face sqrt(f x base x attenuation_color^(thickness / attenuation_distance)), f the sum of the two transmissions, at most 1",
        alpha: "coverage",
    },
    Rule {
        name: "transmission",
        when: "`specular_transmission` + `diffuse_transmission` > 0 (`KHR_materials_transmission`, thin)",
        t: "f x base",
        alpha: "coverage",
    },
    Rule {
        name: "multiply",
        when: "`AlphaMode::Multiply` (the framebuffer times the colour: Bevy's stained glass)",
        t: "base",
        alpha: "1",
    },
    Rule {
        name: "blend",
        when: "`AlphaMode::Blend` or `Premultiplied` (glTF `BLEND`)",
        t: "base (premultiplied: base / a)",
        alpha: "a",
    },
    Rule {
        name: "textured",
        when: "a `base_color_texture` on a row above but `override` (the caster pass reads no texture yet)",
        t: "0",
        alpha: "Bevy's shadow pass: a >= 0.05 per texel",
    },
    Rule {
        name: "cutout",
        when: "`AlphaMode::Mask(c)` or `AlphaToCoverage` (glTF `MASK`)",
        t: "0",
        alpha: "Bevy's shadow pass: a >= c per texel (`AlphaToCoverage`: a >= 0.05)",
    },
    Rule {
        name: "opaque",
        when: "anything else (`AlphaMode::Opaque`, glTF `OPAQUE`)",
        t: "0",
        alpha: "Bevy's shadow pass",
    },
];

/// The row `material` takes (an index into [`RULES`]) and its class. Here base is the linear
/// base colour's rgb and a its alpha; "coverage" is 1 for `Opaque` and `Mask` glass (glTF
/// transmission glass is `OPAQUE`: the transmission is its translucency) and a for the
/// blended modes. `forced`: the entity's `CssmCaster`, if any (its `transmission`).
pub fn classify(
    material: &StandardMaterial,
    forced: Option<Option<LinearRgba>>,
) -> (usize, CasterClass) {
    let c = material.base_color.to_linear();
    let base = Vec3::new(c.red, c.green, c.blue);
    let a = c.alpha.clamp(0.0, 1.0);
    let coverage = match material.alpha_mode {
        AlphaMode::Blend | AlphaMode::Premultiplied | AlphaMode::Multiply => a,
        _ => 1.0,
    };
    let f = (material.specular_transmission + material.diffuse_transmission).clamp(0.0, 1.0);
    let kit = |t: Vec3, alpha: f32| CasterClass::Kit {
        t: t.clamp(Vec3::ZERO, Vec3::ONE),
        alpha: alpha.clamp(0.0, 1.0),
    };
    if material.alpha_mode == AlphaMode::Add {
        return (0, CasterClass::None);
    }
    if let Some(Some(o)) = forced {
        return (1, kit(Vec3::new(o.red, o.green, o.blue), o.alpha));
    }
    // A texture's colour and alpha vary per texel and the caster pass reads factors only: Bevy's
    // own pass, which alpha-tests the texture per texel (foliage and decals keep their cut-out
    // shadows instead of casting their factor's colour).
    let translucent = f > 0.0
        || matches!(
            material.alpha_mode,
            AlphaMode::Blend | AlphaMode::Premultiplied | AlphaMode::Multiply
        );
    if translucent && material.base_color_texture.is_some() && forced.is_none() {
        return (6, CasterClass::Bevy);
    }
    if f > 0.0 {
        if material.thickness > 0.0 {
            // Beer-Lambert over the thickness, the whole crossing split evenly between the
            // volume's two faces (each casts, so the two together give the whole).
            let at = material.attenuation_color.to_linear();
            let ratio = if material.attenuation_distance.is_finite()
                && material.attenuation_distance > 0.0
            {
                material.thickness / material.attenuation_distance
            } else {
                0.0
            };
            let absorbed = Vec3::new(at.red, at.green, at.blue).powf(ratio);
            return (2, kit((f * base * absorbed).map(f32::sqrt), coverage));
        }
        return (3, kit(f * base, coverage));
    }
    match material.alpha_mode {
        AlphaMode::Multiply => (4, kit(base, 1.0)),
        AlphaMode::Blend => (5, kit(base, a)),
        AlphaMode::Premultiplied => (5, kit(base / a.max(1e-4), a)),
        _ if forced.is_some() => (5, kit(base, a)),
        AlphaMode::Mask(_) | AlphaMode::AlphaToCoverage => (7, CasterClass::Bevy),
        _ => (8, CasterClass::Bevy),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn each_row_gives_what_the_table_says() {
        let linear = |r, g, b, a| Color::LinearRgba(LinearRgba::new(r, g, b, a));
        let blend = StandardMaterial {
            base_color: linear(0.2, 0.4, 0.9, 0.5),
            alpha_mode: AlphaMode::Blend,
            ..default()
        };
        assert_eq!(
            classify(&blend, None),
            (
                5,
                CasterClass::Kit {
                    t: Vec3::new(0.2, 0.4, 0.9),
                    alpha: 0.5
                }
            )
        );
        let glass = StandardMaterial {
            base_color: linear(0.9, 0.3, 0.2, 1.0),
            specular_transmission: 1.0,
            ..default()
        };
        assert_eq!(
            classify(&glass, None),
            (
                3,
                CasterClass::Kit {
                    t: Vec3::new(0.9, 0.3, 0.2),
                    alpha: 1.0
                }
            )
        );
        // gltf_panes's AmberBlock: thickness 0.1, attenuation distance 0.05: colour^2 per crossing.
        let amber = StandardMaterial {
            specular_transmission: 1.0,
            thickness: 0.1,
            attenuation_distance: 0.05,
            attenuation_color: linear(1.0, 0.6, 0.2, 1.0),
            ..default()
        };
        let (row, class) = classify(&amber, None);
        assert_eq!(RULES[row].name, "volume");
        let CasterClass::Kit { t, alpha } = class else {
            panic!("{class:?}")
        };
        assert!(close(t * t, Vec3::new(1.0, 0.36, 0.04)), "{t}");
        assert_eq!(alpha, 1.0);
        let multiply = StandardMaterial {
            base_color: linear(0.5, 0.7, 0.2, 0.3),
            alpha_mode: AlphaMode::Multiply,
            ..default()
        };
        assert_eq!(
            classify(&multiply, None),
            (
                4,
                CasterClass::Kit {
                    t: Vec3::new(0.5, 0.7, 0.2),
                    alpha: 1.0
                }
            )
        );
        for (mode, row) in [
            (AlphaMode::Mask(0.5), 7),
            (AlphaMode::AlphaToCoverage, 7),
            (AlphaMode::Opaque, 8),
        ] {
            let m = StandardMaterial {
                alpha_mode: mode,
                ..default()
            };
            assert_eq!(classify(&m, None), (row, CasterClass::Bevy), "{mode:?}");
        }
        let add = StandardMaterial {
            alpha_mode: AlphaMode::Add,
            ..default()
        };
        assert_eq!(classify(&add, None), (0, CasterClass::None));
        let forced = classify(
            &StandardMaterial::default(),
            Some(Some(LinearRgba::new(0.1, 0.2, 0.3, 0.4))),
        );
        assert_eq!(
            forced,
            (
                1,
                CasterClass::Kit {
                    t: Vec3::new(0.1, 0.2, 0.3),
                    alpha: 0.4
                }
            )
        );
        // A bare CssmCaster on an opaque material casts its base colour as a blended pane.
        let tagged = StandardMaterial {
            base_color: linear(0.3, 0.6, 0.9, 0.8),
            ..default()
        };
        assert_eq!(
            classify(&tagged, Some(None)),
            (
                5,
                CasterClass::Kit {
                    t: Vec3::new(0.3, 0.6, 0.9),
                    alpha: 0.8
                }
            )
        );
    }
}
