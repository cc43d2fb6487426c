//! Line-by-line checks of OBJ and MTL text before tobj parses it: tobj reports *what* failed but
//! not *where*, and accepts NaN and infinite numbers. Every error here names the file and line.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// Files an OBJ refers to, found while checking it.
#[derive(Debug, Default)]
pub struct ObjRefs {
    pub mtllibs: Vec<PathBuf>,
}

fn floats<'a>(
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

/// A value a material sets that tobj keeps as text (Tf, Tr), with its line for later messages.
#[derive(Debug, Clone)]
pub struct MtlExtras {
    pub material: String,
    pub transmission: Option<[f32; 3]>,
    pub transparency: Option<f32>,
    /// `Tf_spectral` samples.
    pub spectral: Option<Vec<f32>>,
    /// (texture path as written, MTL file, line) for map_Kd and map_d.
    pub textures: Vec<(String, PathBuf, usize)>,
}

/// Checks an MTL file: numbers finite and in range, textures present. Returns Tf/Tr per material,
/// which tobj leaves unparsed.
pub fn check_mtl(path: &Path, text: &str) -> Result<Vec<MtlExtras>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out: Vec<MtlExtras> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut words = content.split_whitespace();
        let Some(tag) = words.next() else { continue };
        if tag == "newmtl" {
            let name = content["newmtl".len()..].trim();
            if name.is_empty() {
                bail!("{}:{line}: `newmtl` names no material", path.display());
            }
            out.push(MtlExtras {
                material: name.to_string(),
                transmission: None,
                transparency: None,
                spectral: None,
                textures: Vec::new(),
            });
            continue;
        }
        let Some(current) = out.last_mut() else {
            if matches!(
                tag,
                "Kd" | "Ka" | "Ks" | "Tf" | "d" | "Tr" | "map_Kd" | "map_d"
            ) {
                bail!("{}:{line}: `{tag}` before any `newmtl`", path.display());
            }
            continue;
        };
        match tag {
            "Kd" | "Ka" | "Ks" | "Ke" => {
                let v = floats(path, line, tag, words, 3, 3)?;
                if v.iter().any(|x| *x < 0.0) {
                    bail!("{}:{line}: `{tag}` must not be negative", path.display());
                }
            }
            "Tf" => {
                let list: Vec<&str> = words.collect();
                if matches!(list.first(), Some(&"xyz") | Some(&"spectral")) {
                    bail!(
                        "{}:{line}: `Tf {}` is not supported; give `Tf r g b` (linear, 0 to 1)",
                        path.display(),
                        list[0]
                    );
                }
                let v = floats(path, line, "Tf", list.into_iter(), 1, 3)?;
                let rgb = if v.len() == 1 {
                    [v[0]; 3]
                } else if v.len() == 3 {
                    [v[0], v[1], v[2]]
                } else {
                    bail!("{}:{line}: `Tf` takes 1 or 3 numbers", path.display());
                };
                if rgb.iter().any(|x| !(0.0..=1.0).contains(x)) {
                    bail!("{}:{line}: `Tf` (transmission) must lie in [0, 1] per channel, found {rgb:?}", path.display());
                }
                current.transmission = Some(rgb);
            }
            "Tf_spectral" => {
                let v = floats(path, line, "Tf_spectral", words, 2, 64)?;
                if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                    bail!(
                        "{}:{line}: `Tf_spectral` samples must lie in [0, 1]",
                        path.display()
                    );
                }
                current.spectral = Some(v);
            }
            "d" | "Tr" => {
                let list: Vec<&str> = words.filter(|w| *w != "-halo").collect();
                let v = floats(path, line, tag, list.into_iter(), 1, 1)?[0];
                if !(0.0..=1.0).contains(&v) {
                    bail!(
                        "{}:{line}: `{tag}` must lie in [0, 1], found {v}",
                        path.display()
                    );
                }
                if tag == "Tr" {
                    current.transparency = Some(v);
                }
            }
            "map_Kd" | "map_d" => {
                // Options such as `-bm 1` are not supported; the last word is the file.
                let name = content[tag.len()..].trim();
                if name.is_empty() {
                    bail!("{}:{line}: `{tag}` names no texture", path.display());
                }
                if name.starts_with('-') {
                    bail!(
                        "{}:{line}: `{tag}` options (`{name}`) are not supported",
                        path.display()
                    );
                }
                let tex = dir.join(name);
                if !tex.is_file() {
                    bail!(
                        "{}:{line}: texture {} does not exist",
                        path.display(),
                        tex.display()
                    );
                }
                current
                    .textures
                    .push((name.to_string(), path.to_path_buf(), line));
            }
            _ => {}
        }
    }
    Ok(out)
}
