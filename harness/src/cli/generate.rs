//! `cssm generate`: one of the paper's scenes.

use std::path::PathBuf;

use anyhow::Result;
use clap::builder::{PossibleValue, PossibleValuesParser};

use crate::generate::{self, GENERATORS};
use crate::kit::validate;

/// Write one of the generated scenes (the paper's figures as OBJ, MTL, textures and a scene file; a glTF test scene).
#[derive(clap::Args)]
pub struct Args {
    /// The scene's name.
    #[arg(value_parser = generators())]
    pub name: String,
    /// Output folder (default: scenes/NAME for the small committed ones, out/NAME for the
    /// others).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The generator table's names, each with what it stands for as help.
fn generators() -> PossibleValuesParser {
    PossibleValuesParser::new(
        GENERATORS
            .iter()
            .map(|g| PossibleValue::new(g.name).help(g.about)),
    )
}

pub fn run(args: Args) -> Result<()> {
    let generator = generate::find(&args.name)?;
    let out = args.out.unwrap_or_else(|| {
        if generator.committed {
            validate::repo_root().join("scenes").join(&args.name)
        } else {
            PathBuf::from("out").join(&args.name)
        }
    });
    eprintln!(
        "cssm: generating {} ({}) into {}",
        args.name,
        generator.about,
        out.display()
    );
    generate::generate(&args.name, &out)?;
    println!("wrote {}", out.display());
    Ok(())
}
