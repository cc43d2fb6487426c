//! Rows of numbers, one a line, comma-separated (probe points, particles): blank lines and `#`
//! comments skipped, every field a finite number, the field count one of those allowed. Errors
//! name the file and line.

use anyhow::{bail, Result};

/// (1-based line, numbers) of each row of `text` (named `name` in errors). `shapes` lists the
/// allowed field counts; `expected` describes them for the error (`x,y,z or x,y,z,nx,ny,nz`).
pub fn rows(
    name: &str,
    text: &str,
    shapes: &[usize],
    expected: &str,
) -> Result<Vec<(usize, Vec<f32>)>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_t = line.trim();
        if line_t.is_empty() || line_t.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line_t.split(',').map(str::trim).collect();
        if !shapes.contains(&fields.len()) {
            bail!(
                "{name}:{}: expected {expected}, found {} fields",
                i + 1,
                fields.len()
            );
        }
        let mut values = Vec::with_capacity(fields.len());
        for f in &fields {
            let v: f32 = f
                .parse()
                .map_err(|_| anyhow::anyhow!("{name}:{}: `{f}` is not a number", i + 1))?;
            if !v.is_finite() {
                bail!("{name}:{}: `{f}` is not finite", i + 1);
            }
            values.push(v);
        }
        out.push((i + 1, values));
    }
    Ok(out)
}
