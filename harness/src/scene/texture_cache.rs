//! One decode per texture file and one texture per (file, use), shared by every material that
//! names it: an atlas named by 45 materials is decoded, mipmapped and uploaded once. Decoding
//! and mip chains run on every core, one file or texture per task.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Result;

use super::mtl::MtlRecord;
use super::texture::{self, Decoded};
use super::TextureImage;

/// What a material makes of a texture file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum TextureUse {
    /// `map_Kd`: sRGB colour.
    Color,
    /// `map_d`: scalar coverage from `-imfchan` (or the file's own rule when None).
    Mask(Option<char>),
    /// An albedo's alpha as coverage (no `map_d`, the albedo's alpha varies).
    AlbedoAlpha,
}

/// The decoded files and built textures of a set of MTL records.
pub struct TextureCache {
    files: BTreeMap<PathBuf, Arc<Decoded>>,
    textures: BTreeMap<(PathBuf, TextureUse), Arc<TextureImage>>,
}

impl TextureCache {
    /// Decodes every file `records` name, once each, then builds each texture the materials
    /// will take, once each. A file that fails to decode is an error naming the first MTL line
    /// that names it.
    pub fn build(records: &[MtlRecord]) -> Result<Self> {
        let mut first_at: BTreeMap<PathBuf, String> = BTreeMap::new();
        for r in records {
            for t in [&r.map_kd, &r.map_d].into_iter().flatten() {
                first_at
                    .entry(t.path.clone())
                    .or_insert_with(|| format!("{}:{}", r.file.display(), t.line));
            }
        }
        let jobs: Vec<(PathBuf, String)> = first_at.into_iter().collect();
        let decoded = parallel(&jobs, |(path, at)| Decoded::open(path, at))?;
        let files: BTreeMap<PathBuf, Arc<Decoded>> = jobs
            .into_iter()
            .map(|(p, _)| p)
            .zip(decoded.into_iter().map(Arc::new))
            .collect();
        let mut wanted: BTreeSet<(PathBuf, TextureUse)> = BTreeSet::new();
        for r in records {
            if let Some(t) = &r.map_kd {
                wanted.insert((t.path.clone(), TextureUse::Color));
            }
            match (&r.map_d, &r.map_kd) {
                (Some(t), _) => {
                    wanted.insert((t.path.clone(), TextureUse::Mask(t.channel)));
                }
                (None, Some(t)) if files[&t.path].has_varying_alpha() => {
                    wanted.insert((t.path.clone(), TextureUse::AlbedoAlpha));
                }
                _ => {}
            }
        }
        let keys: Vec<(PathBuf, TextureUse)> = wanted.into_iter().collect();
        let built = parallel(&keys, |(path, usage)| Ok(make(path, *usage, &files[path])))?;
        Ok(Self {
            files,
            textures: keys
                .into_iter()
                .zip(built.into_iter().map(Arc::new))
                .collect(),
        })
    }

    /// The decoded file at `path` (built by `build` for every file its records name).
    pub fn file(&self, path: &Path) -> &Decoded {
        &self.files[path]
    }

    /// The texture of `path` for `usage` (built by `build` for every use its records make).
    pub fn texture(&self, path: &Path, usage: TextureUse) -> Arc<TextureImage> {
        self.textures[&(path.to_path_buf(), usage)].clone()
    }

    /// (files decoded, textures built).
    pub fn counts(&self) -> (usize, usize) {
        (self.files.len(), self.textures.len())
    }
}

fn make(path: &Path, usage: TextureUse, decoded: &Decoded) -> TextureImage {
    match usage {
        TextureUse::Color => texture::color_texture(path, decoded),
        TextureUse::Mask(channel) => {
            texture::coverage_texture(path, decoded.size(), &decoded.mask_coverage(channel))
        }
        TextureUse::AlbedoAlpha => {
            texture::coverage_texture(path, decoded.size(), &decoded.alpha_coverage())
        }
    }
}

/// `f` over `jobs` on every core, results in order; the first error in order wins.
fn parallel<J: Sync, T: Send>(jobs: &[J], f: impl Fn(&J) -> Result<T> + Sync) -> Result<Vec<T>> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2)
        .clamp(1, 16);
    let chunk = jobs.len().div_ceil(threads).max(1);
    let f = &f;
    let parts: Vec<Result<Vec<T>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Result<Vec<T>>>()))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("texture thread"))
            .collect()
    });
    let mut out = Vec::with_capacity(jobs.len());
    for p in parts {
        out.extend(p?);
    }
    Ok(out)
}
