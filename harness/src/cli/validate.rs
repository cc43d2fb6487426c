//! `cssm validate`: naga and Tint over every composition of the kit.

use anyhow::{bail, Result};

use crate::kit::validate;

/// Validate every WGSL module with naga (and Tint, when node and `npm ci` are there).
#[derive(clap::Args)]
pub struct Args {}

pub fn run(_: Args) -> Result<()> {
    let root = validate::repo_root();
    let tint = match validate::tint_available(&root) {
        Ok(()) => {
            let scratch =
                std::env::temp_dir().join(format!("cssm-validate-{}", std::process::id()));
            let reports = validate::tint_check_all(&root, &scratch);
            let _ = std::fs::remove_dir_all(&scratch);
            Some(reports?)
        }
        Err(why) => {
            eprintln!("cssm: Tint check skipped: {why}");
            None
        }
    };
    let mut failed = 0;
    for (name, composed) in validate::all_composed()? {
        let naga = validate::naga_check_composed(&composed);
        let naga_word = match &naga {
            Ok(r) => format!(
                "naga ok ({} entry points, {} backend outputs)",
                r.entry_points.len(),
                r.outputs.len()
            ),
            Err(_) => "naga FAILED".into(),
        };
        let tint_report = tint
            .as_ref()
            .and_then(|t| t.iter().find(|r| r.name == name));
        let tint_errors: Vec<String> = tint_report
            .map(|r| {
                r.errors()
                    .map(|m| format!("{}: {}", m.location, m.message))
                    .collect()
            })
            .unwrap_or_default();
        let tint_word = match (&tint, tint_errors.is_empty()) {
            (None, _) => "tint skipped",
            (Some(_), true) => "tint ok",
            (Some(_), false) => "tint FAILED",
        };
        let ok = naga.is_ok() && tint_errors.is_empty();
        if !ok {
            failed += 1;
        }
        println!(
            "{} {name:<32} {naga_word}; {tint_word}",
            if ok { "ok  " } else { "FAIL" }
        );
        if let Err(e) = naga {
            println!("     {e:#}");
        }
        for e in tint_errors {
            println!("     {e}");
        }
    }
    if failed > 0 {
        bail!("{failed} module(s) failed validation");
    }
    Ok(())
}
