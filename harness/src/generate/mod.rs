//! Scene generators for the paper's figures (OBJ + MTL + PNG textures + a scene file) and a glTF
//! test scene (gltf_panes.rs), written
//! deterministically, so the small ones are committed under scenes/ (a test regenerates them and
//! compares) and the large one (the million-triangle game scene) is generated on demand.

pub mod atlas;
pub mod bottles;
pub mod building;
pub mod game;
pub mod gltf_panes;
pub mod hall;
pub mod obj_writer;
pub mod scarf_gel;
pub mod smoke_pipes;

use std::path::Path;

use anyhow::{Context as _, Result};

/// One generator: its name, the paper figure it stands for, whether its output is committed.
pub struct Generator {
    pub name: &'static str,
    pub about: &'static str,
    /// Committed under scenes/<name>/ (small); otherwise generated where asked.
    pub committed: bool,
    pub write: fn(&Path) -> Result<()>,
}

pub const GENERATORS: &[Generator] = &[
    Generator {
        name: "bottles",
        about: "Figure 1: green, amber and blue glass bottles (one with a white label) on a white table",
        committed: true,
        write: bottles::write,
    },
    Generator {
        name: "scarf_gel",
        about: "Figure 5: a red scarf of opaque threads (coverage) beside a red theatre gel (transmission)",
        committed: true,
        write: scarf_gel::write,
    },
    Generator {
        name: "building",
        about: "Figure 8: a building with two layered glass roofs, windows and a glass floor",
        committed: true,
        write: building::write,
    },
    Generator {
        name: "hall",
        about: "Figures 3-4: a shaft of light through a high window and a blue glass statue, with fog planes",
        committed: true,
        write: hall::write,
    },
    Generator {
        name: "smoke_pipes",
        about: "Figure 6: white, orange (transmissive) and cyan pipes in particle smoke that casts and receives",
        committed: true,
        write: smoke_pipes::write,
    },
    Generator {
        name: "atlas",
        about: "Game-style content: a block world on one texture atlas (cut-out leaves and fences, water, stained glass)",
        committed: true,
        write: atlas::write,
    },
    Generator {
        name: "gltf_panes",
        about: "glTF as Blender exports it: transmission glass, overlapping BLEND panes, a MASK fence, a volume block, a pane 40 m away, a sun and a camera",
        committed: true,
        write: gltf_panes::write,
    },
    Generator {
        name: "game",
        about: "Figure 7 stand-in: about a million triangles of terrain, houses with coloured windows, trees with cut-out leaves",
        committed: false,
        write: game::write,
    },
];

pub fn find(name: &str) -> Result<&'static Generator> {
    GENERATORS.iter().find(|g| g.name == name).ok_or_else(|| {
        let names: Vec<&str> = GENERATORS.iter().map(|g| g.name).collect();
        anyhow::anyhow!(
            "unknown scene generator {name:?}; available: {}",
            names.join(", ")
        )
    })
}

/// Writes scene `name` into `dir`.
pub fn generate(name: &str, dir: &Path) -> Result<()> {
    let g = find(name)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    (g.write)(dir)
}
