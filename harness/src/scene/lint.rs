//! Line-by-line checks of OBJ text before tobj parses it: tobj reports *what* failed but not
//! *where*, and accepts NaN and infinite numbers. Every error here names the file and line. (MTL
//! files are parsed by mtl.rs.)

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// Files an OBJ refers to, found while checking it.
#[derive(Debug, Default)]
pub struct ObjRefs {
    pub mtllibs: Vec<PathBuf>,
}

pub fn floats<'a>(
    file: &Path,
    line: usize,
    what: &str,
    words: impl Iterator<Item = &'a str>,
    min: usize,
    max: usize,
) -> Result<Vec<f32>> {
    let mut out = Vec::new();
    for w in words {
        let v: f32 = w.parse().map_err(|_| {
            anyhow::anyhow!("{}:{line}: `{what}`: `{w}` is not a number", file.display())
        })?;
        if !v.is_finite() {
            bail!(
                "{}:{line}: `{what}`: {w} is not finite (NaN and infinity are rejected)",
                file.display()
            );
        }
        out.push(v);
    }
    if out.len() < min || out.len() > max {
        bail!(
            "{}:{line}: `{what}` takes {} numbers, found {}",
            file.display(),
            if min == max {
                min.to_string()
            } else {
                format!("{min} to {max}")
            },
            out.len()
        );
    }
    Ok(out)
}

/// Checks an OBJ file's text: finite numbers, faces with at least 3 corners whose indices exist,
/// and `mtllib` files that exist next to it.
pub fn check_obj(path: &Path, text: &str) -> Result<ObjRefs> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let (mut nv, mut nvt, mut nvn) = (0i64, 0i64, 0i64);
    let mut refs = ObjRefs::default();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut words = content.split_whitespace();
        let Some(tag) = words.next() else { continue };
        match tag {
            "v" => {
                floats(path, line, "v", words, 3, 4)?;
                nv += 1;
            }
            "vt" => {
                floats(path, line, "vt", words, 1, 3)?;
                nvt += 1;
            }
            "vn" => {
                floats(path, line, "vn", words, 3, 3)?;
                nvn += 1;
            }
            "f" => {
                let corners: Vec<&str> = words.collect();
                if corners.len() < 3 {
                    bail!(
                        "{}:{line}: a face needs at least 3 vertices, found {}",
                        path.display(),
                        corners.len()
                    );
                }
                for c in corners {
                    for (k, (part, count, kind)) in c
                        .split('/')
                        .zip([(nv, "v"), (nvt, "vt"), (nvn, "vn")])
                        .map(|(p, (n, k))| (p, n, k))
                        .enumerate()
                    {
                        if part.is_empty() {
                            if k == 0 {
                                bail!(
                                    "{}:{line}: face corner `{c}` has no vertex index",
                                    path.display()
                                );
                            }
                            continue;
                        }
                        let idx: i64 = part.parse().map_err(|_| {
                            anyhow::anyhow!(
                                "{}:{line}: face corner `{c}`: `{part}` is not an index",
                                path.display()
                            )
                        })?;
                        let ok = (idx > 0 && idx <= count) || (idx < 0 && -idx <= count);
                        if !ok {
                            bail!(
                                "{}:{line}: face corner `{c}` refers to {kind} {idx}, but only {count} {kind} lines precede it (OBJ indices start at 1)",
                                path.display()
                            );
                        }
                    }
                }
            }
            "mtllib" => {
                let name = content["mtllib".len()..].trim();
                if name.is_empty() {
                    bail!("{}:{line}: `mtllib` names no file", path.display());
                }
                let mtl = dir.join(name);
                if !mtl.is_file() {
                    bail!(
                        "{}:{line}: material library {} does not exist",
                        path.display(),
                        mtl.display()
                    );
                }
                refs.mtllibs.push(mtl);
            }
            _ => {}
        }
    }
    if nv == 0 {
        bail!(
            "{}: no vertices (`v` lines): not an OBJ mesh",
            path.display()
        );
    }
    Ok(refs)
}
