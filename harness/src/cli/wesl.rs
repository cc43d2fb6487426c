//! `cssm wesl`: the kit as a WESL package.

use std::path::PathBuf;

use anyhow::Result;

use crate::kit::wesl;

/// Write the kit as a WESL package (wesl.toml, shaders/*.wesl, and weslBundle.js with a
/// package.json for wesl-js), generated from wgsl/:
/// each module imports what its `requires:` names; receivers import the method's
/// visibility module under `@if(visibility_cssm2)` (and so on), a feature flag the linker
/// sets. Use it as the package `cssm`: `import cssm::cssm2_lookup::cssm2_shadowed_light_color;`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder to write the package into.
    #[arg(long, default_value = "out/wesl")]
    pub out: PathBuf,
    /// Also write these shaders (outside the kit, composed by their `requires:` and
    /// `composes-with:` headers) as WESL modules importing the package, into OUT/user/.
    #[arg(long = "user", value_name = "FILE", num_args = 1..)]
    pub user: Vec<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let n = wesl::write(&args.out, &args.user)?;
    println!(
        "wrote {n} modules of the WESL package `{}` to {} (wesl.toml, shaders/, weslBundle.js, package.json){}",
        wesl::PACKAGE,
        args.out.display(),
        if args.user.is_empty() {
            String::new()
        } else {
            format!(" and {} user module(s) to user/", args.user.len())
        }
    );
    Ok(())
}
