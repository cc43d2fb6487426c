//! `cssm stress`: the numerical-stability sweep of docs/stability.md.

use std::path::PathBuf;

use anyhow::Result;

use super::options;
use crate::studies::stress;

/// The numerical-stability sweep of docs/stability.md: acne, light leaks, the error of
/// stacked sheets and NaN/inf over light angles, formats, sheet counts and spacings, methods,
/// depth ranges, distance from the origin, map sizes, a spot light and extreme t and alpha;
/// one factor at a time around a base cell. Unsafe cells are results (the envelope's edge),
/// not failures.
#[derive(clap::Args)]
pub struct Args {
    /// A short sweep (about a third of the cells), for a quick look.
    #[arg(long)]
    pub quick: bool,
    /// Print one JSON record per cell instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Scratch folder for the generated cells.
    #[arg(long, default_value = "out/stress")]
    pub out: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let ctx = options::gpu()?;
    let rows = stress::sweep::sweep(&ctx, &args.out, args.quick, |i, n, what| {
        eprintln!("cssm: stress cell {}/{n}: {what}", i + 1);
    });
    if args.json {
        return options::print_json(&rows);
    }
    println!(
        "adapter {}; {} seeds per cell; safe: acne and leak <= {}, stack error <= {} standard errors, no NaN/inf\n",
        ctx.adapter_summary(),
        stress::SEEDS,
        stress::ACNE_LEAK_LIMIT,
        stress::STACK_LIMIT_SE
    );
    print!("{}", stress::table(&rows));
    Ok(())
}
