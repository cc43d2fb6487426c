//! MTL files, parsed line by line: every statement the material conventions (materials.rs) read,
//! texture statements with their options, and an error naming the file and line for anything
//! malformed. tobj sees only the `newmtl` names (to number the OBJ's `usemtl`s).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use super::lint::floats;

/// A value and the line it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct At<T> {
    pub value: T,
    pub line: usize,
}

/// A texture statement (`map_Kd`, `map_d`) with its options.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// The file, resolved next to the MTL (backslashes read as separators).
    pub path: PathBuf,
    /// As written.
    pub written: String,
    pub line: usize,
    /// `-s u v` and `-o u v`: OBJ texture space (v up), uv' = uv * scale + offset.
    pub scale: [f32; 2],
    pub offset: [f32; 2],
    /// `-clamp on`.
    pub clamp: bool,
    /// `-imfchan r|g|b|m|l|z`: which channel a scalar texture is read from.
    pub channel: Option<char>,
    /// A note when the file was found somewhere other than where it was written.
    pub relocated: Option<String>,
}

/// One `newmtl` block as written.
#[derive(Clone, Debug, Default)]
pub struct MtlRecord {
    pub name: String,
    pub file: PathBuf,
    pub line: usize,
    pub kd: Option<[f32; 3]>,
    pub ks: Option<[f32; 3]>,
    pub ns: Option<f32>,
    pub tf: Option<At<[f32; 3]>>,
    pub tf_spectral: Option<Vec<f32>>,
    pub d: Option<At<f32>>,
    pub tr: Option<At<f32>>,
    pub illum: Option<At<u32>>,
    pub map_kd: Option<TextureRef>,
    pub map_d: Option<TextureRef>,
}

impl MtlRecord {
    /// `file:line` of the material's `newmtl`.
    pub fn at(&self) -> String {
        format!("{}:{}", self.file.display(), self.line)
    }
}

fn flag(path: &Path, line: usize, option: &str, value: Option<&str>) -> Result<bool> {
    match value {
        Some("on") => Ok(true),
        Some("off") => Ok(false),
        _ => bail!(
            "{}:{line}: texture option `{option}` takes `on` or `off`",
            path.display()
        ),
    }
}

/// Parses `[options] file` after a texture keyword.
fn texture_ref(path: &Path, line: usize, tag: &str, rest: &str) -> Result<TextureRef> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut words = rest.split_whitespace().peekable();
    let mut tex = TextureRef {
        path: PathBuf::new(),
        written: String::new(),
        line,
        scale: [1.0, 1.0],
        offset: [0.0, 0.0],
        clamp: false,
        channel: None,
        relocated: None,
    };
    // Up to `max` numbers after an option, as many as parse.
    fn numbers<'a>(
        words: &mut std::iter::Peekable<impl Iterator<Item = &'a str>>,
        max: usize,
    ) -> Vec<f32> {
        let mut out = Vec::new();
        while out.len() < max {
            match words.peek().and_then(|w| w.parse::<f32>().ok()) {
                Some(v) => {
                    out.push(v);
                    words.next();
                }
                None => break,
            }
        }
        out
    }
    while let Some(&w) = words.peek() {
        if !w.starts_with('-') || w.len() < 2 || w[1..].parse::<f32>().is_ok() {
            break;
        }
        words.next();
        let option = w;
        let bad = |what: &str| {
            anyhow::anyhow!(
                "{}:{line}: `{tag}` option `{option}` {what}",
                path.display()
            )
        };
        match option {
            "-s" | "-o" | "-t" => {
                let v = numbers(&mut words, 3);
                if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    return Err(bad("takes 1 to 3 finite numbers"));
                }
                let uv = [
                    v[0],
                    *v.get(1).unwrap_or(&if option == "-s" { 1.0 } else { 0.0 }),
                ];
                match option {
                    "-s" => tex.scale = uv,
                    "-o" => tex.offset = uv,
                    _ => {} // turbulence: ignored
                }
            }
            "-bm" | "-boost" | "-texres" => {
                if numbers(&mut words, 1).is_empty() {
                    return Err(bad("takes a number"));
                }
            }
            "-mm" => {
                if numbers(&mut words, 2).len() != 2 {
                    return Err(bad("takes two numbers (base, gain)"));
                }
            }
            "-clamp" => tex.clamp = flag(path, line, option, words.next())?,
            "-blendu" | "-blendv" | "-cc" => {
                flag(path, line, option, words.next())?;
            }
            "-imfchan" => match words.next() {
                Some(c @ ("r" | "g" | "b" | "m" | "l" | "z")) => {
                    tex.channel = c.chars().next();
                }
                _ => return Err(bad("takes one of r, g, b, m, l, z")),
            },
            "-type" => {
                words.next();
            }
            _ => return Err(bad("is not an MTL texture option")),
        }
    }
    // The rest of the line is the file name: it may contain spaces.
    let name: Vec<&str> = words.collect();
    let written = name.join(" ");
    if written.is_empty() {
        bail!("{}:{line}: `{tag}` names no texture", path.display());
    }
    // Windows exporters write backslashes (`textures\mask.png`).
    let portable = written.replace('\\', "/");
    let direct = dir.join(&portable);
    let (resolved, relocated) = if direct.is_file() {
        (direct, None)
    } else {
        // Exports often keep the artist's absolute path: look for the bare file name beside the MTL.
        let file_name = Path::new(&portable).file_name().map(|f| dir.join(f));
        match file_name.filter(|f| f.is_file()) {
            Some(f) => {
                let note = format!(
                    "{}:{line}: texture {written} not found there; using {}",
                    path.display(),
                    f.display()
                );
                (f, Some(note))
            }
            None => bail!(
                "{}:{line}: texture {} does not exist",
                path.display(),
                direct.display()
            ),
        }
    };
    tex.path = resolved;
    tex.written = written;
    tex.relocated = relocated;
    Ok(tex)
}

/// Parses an MTL file's text. Numbers must be finite, `Tf`, `d`, `Tr` in [0, 1], `Kd`, `Ks`
/// non-negative, textures present.
pub fn parse(path: &Path, text: &str) -> Result<Vec<MtlRecord>> {
    let mut out: Vec<MtlRecord> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut words = content.split_whitespace();
        let Some(tag) = words.next() else { continue };
        let rest = content[tag.len()..].trim();
        if tag == "newmtl" {
            if rest.is_empty() {
                bail!("{}:{line}: `newmtl` names no material", path.display());
            }
            out.push(MtlRecord {
                name: rest.to_string(),
                file: path.to_path_buf(),
                line,
                ..Default::default()
            });
            continue;
        }
        let Some(current) = out.last_mut() else {
            if matches!(
                tag,
                "Kd" | "Ka" | "Ks" | "Tf" | "d" | "Tr" | "illum" | "map_Kd" | "map_d"
            ) {
                bail!("{}:{line}: `{tag}` before any `newmtl`", path.display());
            }
            continue;
        };
        let unit = |v: f32, what: &str| -> Result<f32> {
            if !(0.0..=1.0).contains(&v) {
                bail!(
                    "{}:{line}: `{what}` must lie in [0, 1], found {v}",
                    path.display()
                );
            }
            Ok(v)
        };
        match tag {
            "Kd" | "Ka" | "Ks" | "Ke" => {
                let v = floats(path, line, tag, words, 1, 3)?;
                if v.iter().any(|x| *x < 0.0) {
                    bail!("{}:{line}: `{tag}` must not be negative", path.display());
                }
                let rgb = if v.len() == 3 {
                    [v[0], v[1], v[2]]
                } else if v.len() == 1 {
                    [v[0]; 3]
                } else {
                    bail!("{}:{line}: `{tag}` takes 1 or 3 numbers", path.display());
                };
                match tag {
                    "Kd" => current.kd = Some(rgb),
                    "Ks" => current.ks = Some(rgb),
                    _ => {}
                }
            }
            "Ns" => current.ns = Some(floats(path, line, tag, words, 1, 1)?[0].max(0.0)),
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
                let rgb = match v.len() {
                    1 => [v[0]; 3],
                    3 => [v[0], v[1], v[2]],
                    _ => bail!("{}:{line}: `Tf` takes 1 or 3 numbers", path.display()),
                };
                if rgb.iter().any(|x| !(0.0..=1.0).contains(x)) {
                    bail!("{}:{line}: `Tf` (transmission) must lie in [0, 1] per channel, found {rgb:?}", path.display());
                }
                current.tf = Some(At { value: rgb, line });
            }
            "Tf_spectral" => {
                let v = floats(path, line, "Tf_spectral", words, 2, 64)?;
                if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                    bail!(
                        "{}:{line}: `Tf_spectral` samples must lie in [0, 1]",
                        path.display()
                    );
                }
                current.tf_spectral = Some(v);
            }
            "d" | "Tr" => {
                let list: Vec<&str> = words.filter(|w| *w != "-halo").collect();
                let v = unit(floats(path, line, tag, list.into_iter(), 1, 1)?[0], tag)?;
                let at = Some(At { value: v, line });
                if tag == "d" {
                    current.d = at;
                } else {
                    current.tr = at;
                }
            }
            "illum" => {
                let v = floats(path, line, tag, words, 1, 1)?[0];
                if v.fract() != 0.0 || !(0.0..=10.0).contains(&v) {
                    bail!(
                        "{}:{line}: `illum` takes a model number 0 to 10, found {v}",
                        path.display()
                    );
                }
                current.illum = Some(At {
                    value: v as u32,
                    line,
                });
            }
            "map_Kd" => current.map_kd = Some(texture_ref(path, line, tag, rest)?),
            "map_d" => current.map_d = Some(texture_ref(path, line, tag, rest)?),
            _ => {}
        }
    }
    Ok(out)
}

/// The MTL text reduced to its `newmtl` lines, for tobj's material numbering.
pub fn names_only(text: &str) -> String {
    text.lines()
        .filter(|l| l.trim_start().starts_with("newmtl"))
        .map(|l| format!("{}\n", l.split('#').next().unwrap_or("").trim()))
        .collect()
}
