//! The bytes a glTF points at: buffers (a file beside it, a `data:` URI, or a GLB's BIN chunk) and
//! images (a file, a `data:` URI or a buffer view), each checked against what the JSON declares,
//! so a short buffer or an accessor past its view is refused with the JSON pointer instead of
//! panicking in a reader.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context as _, Result};

/// `file: /pointer` for messages.
pub fn at(file: &Path, pointer: &str) -> String {
    format!("{}: {pointer}", file.display())
}

/// A `gltf_json::Path` (`meshes[0].primitives[1]`) as a JSON pointer (`/meshes/0/primitives/1`).
pub fn pointer(path: &str) -> String {
    let mut out = String::from("/");
    let mut chars = path.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '.' | '[' => {
                if !out.ends_with('/') {
                    out.push('/');
                }
            }
            ']' | '"' => {}
            other => out.push(other),
        }
        if c == ']' && chars.peek().is_some_and(|&n| n != '.' && n != '[') {
            out.push('/');
        }
    }
    out
}

/// Every buffer's bytes, in order.
pub fn buffers(file: &Path, doc: &gltf::Document, blob: Option<&[u8]>) -> Result<Vec<Vec<u8>>> {
    let dir = file.parent().unwrap_or(Path::new("."));
    doc.buffers()
        .map(|b| {
            let here = at(file, &format!("/buffers/{}", b.index()));
            let bytes = match b.source() {
                gltf::buffer::Source::Bin => blob
                    .ok_or_else(|| {
                        anyhow!("{here}: names the GLB's BIN chunk, which this file does not have")
                    })?
                    .to_vec(),
                gltf::buffer::Source::Uri(uri) => read_uri(dir, uri, &here)?.0,
            };
            if bytes.len() < b.length() {
                bail!(
                    "{here}: byteLength is {} but the data holds {} bytes",
                    b.length(),
                    bytes.len()
                );
            }
            Ok(bytes)
        })
        .collect()
}

/// The bytes behind a URI and the file they came from (None for `data:`).
pub fn read_uri(dir: &Path, uri: &str, here: &str) -> Result<(Vec<u8>, Option<PathBuf>)> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (meta, payload) = rest
            .split_once(',')
            .ok_or_else(|| anyhow!("{here}: a data URI without a comma"))?;
        if !meta.ends_with(";base64") {
            bail!("{here}: only base64 data URIs are read");
        }
        return Ok((base64(payload).with_context(|| here.to_string())?, None));
    }
    if uri.contains("://") {
        bail!(
            "{here}: {uri:?} is not a relative file (the harness reads files and data URIs only)"
        );
    }
    let path = dir.join(percent_decode(uri));
    let bytes =
        std::fs::read(&path).with_context(|| format!("{here}: cannot read {}", path.display()))?;
    Ok((bytes, Some(path)))
}

/// glTF URIs are percent-encoded (`my%20texture.png`).
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let hex = |b: u8| (b as char).to_digit(16);
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Standard base64 (RFC 4648, padding optional).
fn base64(text: &str) -> Result<Vec<u8>> {
    let value = |c: u8| -> Result<u32> {
        Ok(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => bail!("invalid base64 character {:?}", c as char),
        } as u32)
    };
    let clean: Vec<u8> = text
        .bytes()
        .filter(|&c| c != b'=' && !c.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(clean.len() * 3 / 4);
    for chunk in clean.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= value(c)? << (18 - 6 * k);
        }
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..chunk.len().saturating_sub(1)]);
    }
    Ok(out)
}

/// What the loader reads an accessor as; each reader accepts only some layouts (the `gltf`
/// crate's readers panic on the others), so they are checked first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Semantic {
    /// POSITION, NORMAL: float VEC3.
    Vec3,
    /// TEXCOORD_n: float, or normalized unsigned byte or short, VEC2.
    TexCoord,
    /// Indices: unsigned byte, short or int SCALAR.
    Indices,
}

/// Checks that an accessor has the layout its `semantic` needs, at least one element, a stride
/// no smaller than its element, and that every byte it reads lies inside its buffer view and the
/// view inside its buffer (the readers would stop short or panic otherwise).
pub fn check_accessor(
    file: &Path,
    a: &gltf::Accessor,
    semantic: Semantic,
    buffers: &[Vec<u8>],
) -> Result<()> {
    use gltf::accessor::{DataType as D, Dimensions as N};
    let here = at(file, &format!("/accessors/{}", a.index()));
    let (t, n) = (a.data_type(), a.dimensions());
    let ok = match semantic {
        Semantic::Vec3 => t == D::F32 && n == N::Vec3,
        Semantic::TexCoord => {
            n == N::Vec2 && (t == D::F32 || (matches!(t, D::U8 | D::U16) && a.normalized()))
        }
        Semantic::Indices => matches!(t, D::U8 | D::U16 | D::U32) && n == N::Scalar,
    };
    if !ok {
        bail!(
            "{here}: {t:?} {n:?}{} cannot be read as {}",
            if a.normalized() { " (normalized)" } else { "" },
            match semantic {
                Semantic::Vec3 => "a position or normal (float VEC3)",
                Semantic::TexCoord =>
                    "texture coordinates (float, or normalized unsigned byte or short, VEC2)",
                Semantic::Indices => "indices (unsigned byte, short or int SCALAR)",
            }
        );
    }
    if a.count() == 0 {
        bail!("{here}: count is 0");
    }
    if a.sparse().is_some() {
        bail!("{here}: sparse accessors are not read by the harness");
    }
    let Some(view) = a.view() else {
        bail!("{here}: no bufferView (the harness reads no all-zero accessors)");
    };
    let element = a.size();
    let buffer = &buffers[view.buffer().index()];
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer.len()) {
        bail!(
            "{}: bytes from {} ({} of them) lie past the end of buffer {} ({} bytes)",
            at(file, &format!("/bufferViews/{}", view.index())),
            view.offset(),
            view.length(),
            view.buffer().index(),
            buffer.len()
        );
    }
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        bail!(
            "{}: byteStride {stride} is less than the {element}-byte element of {here}",
            at(file, &format!("/bufferViews/{}", view.index()))
        );
    }
    let last = stride
        .checked_mul(a.count() - 1)
        .and_then(|x| x.checked_add(a.offset()))
        .and_then(|x| x.checked_add(element));
    if last.is_none_or(|last| last > view.length()) {
        bail!(
            "{here}: {} elements of {element} bytes (stride {stride}) from offset {} do not fit bufferView {} ({} bytes)",
            a.count(),
            a.offset(),
            view.index(),
            view.length()
        );
    }
    Ok(())
}
