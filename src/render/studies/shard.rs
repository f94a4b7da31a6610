//! Shards of a still, for render farms: `texl render --shard K/N` renders
//! the bands of rows that [`ShardSelection`] gives shard K (band `b` goes to
//! shard `b mod N`, so the costly rows spread over every shard) and writes
//! their exact film accumulators — filter-weighted colour sums and filter
//! weights, also of the rows a band's samples reach beyond its own — with a
//! [`ShardManifest`]; `texl merge` checks that the shards are all of one
//! render, each once, none damaged, and resolves them as one film
//! ([`Film::resolve`], the function every render ends with), so the image
//! is byte-identical to the single-machine render.
//!
//! A shard file is
//!
//! ```text
//! MAGIC (12 bytes) · format version (u32) · total length (u64)
//! · manifest length (u64) · manifest (TOML) · band count (u32)
//! · per band: index (u32), first row (i64), rows (u32), rows × width × (r, g, b, w) f32
//! · checksum of everything before it (u64)
//! ```
//!
//! little-endian; written through `files::OutputFile` (a temporary renamed
//! into place), so a task killed halfway leaves no file under the shard's
//! name, and a truncated or damaged copy fails its length or checksum.

use crate::files::{InputKind, OutputError, OutputFile, ReadError, content_hash, read_bounded};
use crate::render::film::{Image, validate_image_settings};
use crate::render::integrate::band::{BandAccumulators, Film, FilmError, band_count};
use crate::render::integrate::options::{RenderStats, ShardSelection};
use glam::Vec4;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The extension `texl render --shard` writes and `texl merge` reads.
pub const SHARD_EXTENSION: &str = "texlshard";

const MAGIC: &[u8; 12] = b"texl shard\n\0";
const FORMAT_VERSION: u32 = 1;
/// Magic, version, total length, manifest length.
const HEADER_BYTES: usize = 12 + 4 + 8 + 8;

/// What a shard says about itself: what decides the image (every field but
/// the cost ones must be equal in all shards of one render) and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    pub texl_version: String,
    /// This shard's index, from 0, and the number of shards.
    pub shard: u32,
    pub shards: u32,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub filter_radius: u32,
    /// `trace` or `raster`.
    pub mode: String,
    /// The command line's settings that decide the image, as text.
    pub settings: String,
    /// Every file the render read, with a hash of its contents.
    pub inputs: Vec<ManifestInput>,
    /// Cost, not identity: seconds spent rendering and the work done.
    pub cost: ShardCost,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestInput {
    pub path: String,
    /// `files::content_hash` of the file, 16 hex digits.
    pub hash: String,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShardCost {
    pub render_seconds: f64,
    pub bands: u32,
    pub camera_samples: u64,
    pub rays: u64,
    pub shadow_rays: u64,
    pub nan_samples: u64,
    pub infinite_samples: u64,
}

impl ShardCost {
    pub fn from_stats(stats: &RenderStats, bands: u32) -> ShardCost {
        ShardCost {
            render_seconds: stats.elapsed.as_secs_f64(),
            bands,
            camera_samples: stats.camera_samples,
            rays: stats.rays,
            shadow_rays: stats.shadow_rays,
            nan_samples: stats.nan_samples,
            infinite_samples: stats.infinite_samples,
        }
    }
}

impl ShardManifest {
    /// The inputs this process has read (`files::inputs_read`).
    pub fn inputs_read() -> Vec<ManifestInput> {
        crate::files::inputs_read()
            .into_iter()
            .map(|input| ManifestInput {
                path: input.path.display().to_string(),
                hash: format!("{:016x}", input.hash),
            })
            .collect()
    }

    pub fn selection(&self) -> ShardSelection {
        ShardSelection {
            index: self.shard,
            count: self.shards,
        }
    }

    /// How `self` and `other` differ as renders (`None`: the same render,
    /// maybe another shard of it).
    pub fn render_difference(&self, other: &ShardManifest) -> Option<String> {
        let differs = |what: &str, a: &dyn std::fmt::Display, b: &dyn std::fmt::Display| {
            Some(format!("{what} {a}, not {b}"))
        };
        if self.texl_version != other.texl_version {
            return differs("texl version", &self.texl_version, &other.texl_version);
        }
        if self.shards != other.shards {
            return differs("shard count", &self.shards, &other.shards);
        }
        if (self.width, self.height) != (other.width, other.height) {
            return differs(
                "size",
                &format!("{}x{}", self.width, self.height),
                &format!("{}x{}", other.width, other.height),
            );
        }
        if self.samples_per_pixel != other.samples_per_pixel {
            return differs(
                "samples per pixel",
                &self.samples_per_pixel,
                &other.samples_per_pixel,
            );
        }
        if self.mode != other.mode {
            return differs("mode", &self.mode, &other.mode);
        }
        if self.filter_radius != other.filter_radius {
            return differs("filter radius", &self.filter_radius, &other.filter_radius);
        }
        if self.settings != other.settings {
            return Some(format!(
                "settings `{}`, not `{}`",
                self.settings, other.settings
            ));
        }
        // Paths may differ between machines; contents may not.
        for (mine, theirs) in self.inputs.iter().zip(&other.inputs) {
            if mine.hash != theirs.hash {
                return Some(if mine.path == theirs.path {
                    format!("{} has other contents", mine.path)
                } else {
                    format!("input {} differs from {}", mine.path, theirs.path)
                });
            }
        }
        if self.inputs.len() != other.inputs.len() {
            return differs(
                "number of input files",
                &self.inputs.len(),
                &other.inputs.len(),
            );
        }
        None
    }
}

/// Why a shard cannot be written.
#[derive(Debug)]
pub enum ShardWriteError {
    Output(OutputError),
    Manifest(String),
}

impl std::fmt::Display for ShardWriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardWriteError::Output(error) => write!(f, "{error}"),
            ShardWriteError::Manifest(message) => {
                write!(f, "cannot encode the manifest: {message}")
            }
        }
    }
}

impl std::error::Error for ShardWriteError {}

/// The bytes of a shard file holding `film`'s bands.
pub fn encode_shard(manifest: &ShardManifest, film: &Film) -> Result<Vec<u8>, ShardWriteError> {
    let manifest_text =
        toml::to_string(manifest).map_err(|error| ShardWriteError::Manifest(error.to_string()))?;
    let sums: usize = film.bands().iter().map(|b| b.weighted_sums.len()).sum();
    let mut bytes = Vec::with_capacity(HEADER_BYTES + manifest_text.len() + 4 + sums * 16 + 64);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&0u64.to_le_bytes()); // total length, below
    bytes.extend_from_slice(&(manifest_text.len() as u64).to_le_bytes());
    bytes.extend_from_slice(manifest_text.as_bytes());
    bytes.extend_from_slice(&(film.bands().len() as u32).to_le_bytes());
    for band in film.bands() {
        bytes.extend_from_slice(&band.index.to_le_bytes());
        bytes.extend_from_slice(&band.first_row.to_le_bytes());
        bytes.extend_from_slice(&band.rows.to_le_bytes());
        for sum in &band.weighted_sums {
            for lane in sum.to_array() {
                bytes.extend_from_slice(&lane.to_le_bytes());
            }
        }
    }
    let total = bytes.len() as u64 + 8;
    bytes[16..24].copy_from_slice(&total.to_le_bytes());
    let checksum = content_hash(&bytes);
    bytes.extend_from_slice(&checksum.to_le_bytes());
    Ok(bytes)
}

/// Writes a shard atomically (temporary file, then rename).
pub fn write_shard(
    path: &Path,
    manifest: &ShardManifest,
    film: &Film,
) -> Result<(), ShardWriteError> {
    let bytes = encode_shard(manifest, film)?;
    let mut output = OutputFile::create(path).map_err(ShardWriteError::Output)?;
    use std::io::Write;
    output
        .file()
        .write_all(&bytes)
        .map_err(|error| ShardWriteError::Output(output.error(error)))?;
    output.commit().map_err(ShardWriteError::Output)
}

/// A shard file, read and checked on its own.
#[derive(Clone, Debug)]
pub struct ShardFile {
    pub path: PathBuf,
    pub manifest: ShardManifest,
    bands: Vec<BandAccumulators>,
}

/// Why shards cannot be merged; each names the file at fault.
#[derive(Debug)]
pub enum ShardError {
    Read(ReadError),
    NotAShard(PathBuf),
    Version {
        path: PathBuf,
        version: u32,
    },
    Truncated {
        path: PathBuf,
        bytes: u64,
        expected: u64,
    },
    Damaged {
        path: PathBuf,
        what: String,
    },
    NoShards,
    Foreign {
        path: PathBuf,
        reference: PathBuf,
        difference: String,
    },
    Duplicate {
        path: PathBuf,
        other: PathBuf,
        shard: u32,
        shards: u32,
    },
    Missing {
        missing: Vec<u32>,
        shards: u32,
        reference: PathBuf,
    },
}

impl std::fmt::Display for ShardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardError::Read(error) => write!(f, "cannot read {error}"),
            ShardError::NotAShard(path) => {
                write!(f, "{}: not a texl shard file", path.display())
            }
            ShardError::Version { path, version } => write!(
                f,
                "{}: shard format {version}, this texl reads format {FORMAT_VERSION}",
                path.display()
            ),
            ShardError::Truncated {
                path,
                bytes,
                expected,
            } => write!(
                f,
                "{}: truncated shard ({bytes} of {expected} bytes); render this shard again",
                path.display()
            ),
            ShardError::Damaged { path, what } => write!(
                f,
                "{}: damaged shard ({what}); render this shard again",
                path.display()
            ),
            ShardError::NoShards => write!(f, "no shard files given"),
            ShardError::Foreign {
                path,
                reference,
                difference,
            } => write!(
                f,
                "{}: a shard of another render than {} ({difference})",
                path.display(),
                reference.display()
            ),
            ShardError::Duplicate {
                path,
                other,
                shard,
                shards,
            } => write!(
                f,
                "{}: shard {shard}/{shards} again (also {})",
                path.display(),
                other.display()
            ),
            ShardError::Missing {
                missing,
                shards,
                reference,
            } => {
                let list: Vec<String> = missing.iter().map(u32::to_string).collect();
                write!(
                    f,
                    "missing shard{} {} of {shards} (the render of {} has shards 0 to {})",
                    if missing.len() == 1 { "" } else { "s" },
                    list.join(", "),
                    reference.display(),
                    shards - 1
                )
            }
        }
    }
}

impl std::error::Error for ShardError {}

/// A little-endian reader over a shard's bytes that reports running short
/// as damage (the total length was already checked).
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, count: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(count)?;
        let slice = self.bytes.get(self.at..end)?;
        self.at = end;
        Some(slice)
    }

    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    fn i64(&mut self) -> Option<i64> {
        Some(i64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// Reads and checks one shard: format, length, checksum, manifest, and
/// that its bands are exactly those its index owns, each shaped for the
/// image.
pub fn read_shard(path: &Path) -> Result<ShardFile, ShardError> {
    let bytes = read_bounded(path, InputKind::Shard).map_err(ShardError::Read)?;
    decode_shard(path, &bytes)
}

/// [`read_shard`] of bytes already read.
pub fn decode_shard(path: &Path, bytes: &[u8]) -> Result<ShardFile, ShardError> {
    let damaged = |what: &str| ShardError::Damaged {
        path: path.into(),
        what: what.to_string(),
    };
    if bytes.len() < 12 || &bytes[..12] != MAGIC {
        return Err(ShardError::NotAShard(path.into()));
    }
    let mut cursor = Cursor { bytes, at: 12 };
    let Some(version) = cursor.u32() else {
        return Err(ShardError::Truncated {
            path: path.into(),
            bytes: bytes.len() as u64,
            expected: HEADER_BYTES as u64,
        });
    };
    if version != FORMAT_VERSION {
        return Err(ShardError::Version {
            path: path.into(),
            version,
        });
    }
    let expected = cursor.u64().unwrap_or(u64::MAX);
    if (bytes.len() as u64) < expected || bytes.len() < HEADER_BYTES + 8 {
        return Err(ShardError::Truncated {
            path: path.into(),
            bytes: bytes.len() as u64,
            expected: expected.max(HEADER_BYTES as u64 + 8),
        });
    }
    if bytes.len() as u64 != expected {
        return Err(damaged(&format!(
            "{} bytes where its header says {expected}",
            bytes.len()
        )));
    }
    let (body, checksum) = bytes.split_at(bytes.len() - 8);
    if content_hash(body).to_le_bytes() != checksum {
        return Err(damaged("checksum mismatch"));
    }
    let manifest_length = cursor.u64().ok_or_else(|| damaged("no manifest"))?;
    let manifest_bytes = usize::try_from(manifest_length)
        .ok()
        .and_then(|length| cursor.take(length))
        .ok_or_else(|| damaged("manifest length"))?;
    let manifest_text =
        std::str::from_utf8(manifest_bytes).map_err(|_| damaged("manifest is not UTF-8"))?;
    let manifest: ShardManifest = toml::from_str(manifest_text)
        .map_err(|error| damaged(&format!("manifest: {}", error.message())))?;
    let selection = manifest.selection();
    if selection.count == 0 || selection.index >= selection.count {
        return Err(damaged("shard index not below the shard count"));
    }
    validate_image_settings(manifest.width, manifest.height, manifest.samples_per_pixel)
        .map_err(|error| damaged(&error.to_string()))?;
    let band_total = cursor.u32().ok_or_else(|| damaged("no band count"))?;
    let owned = (0..band_count(manifest.height))
        .filter(|&band| selection.owns(band))
        .count();
    if band_total as usize != owned {
        return Err(damaged(&format!(
            "{band_total} bands where shard {}/{} owns {owned}",
            selection.index, selection.count
        )));
    }
    let mut bands = Vec::with_capacity(owned);
    for _ in 0..band_total {
        let (Some(index), Some(first_row), Some(rows)) = (cursor.u32(), cursor.i64(), cursor.u32())
        else {
            return Err(damaged("band header"));
        };
        if !selection.owns(index) || rows > manifest.height + 2 * manifest.filter_radius {
            return Err(damaged(&format!("band {index}")));
        }
        // Within the image's limits, so this cannot overflow.
        let sums = rows as usize * manifest.width as usize;
        let data = cursor
            .take(sums * 16)
            .ok_or_else(|| damaged(&format!("band {index} is short")))?;
        let weighted_sums = data
            .chunks_exact(16)
            .map(|pixel| {
                let lane = |i: usize| {
                    f32::from_le_bytes(pixel[4 * i..4 * i + 4].try_into().expect("four bytes"))
                };
                Vec4::new(lane(0), lane(1), lane(2), lane(3))
            })
            .collect();
        bands.push(BandAccumulators {
            index,
            first_row,
            rows,
            weighted_sums,
        });
    }
    if cursor.at != body.len() {
        return Err(damaged("bytes after the last band"));
    }
    // The shape of every band against the image (a film of this shard alone).
    let film = Film::from_bands(
        manifest.width,
        manifest.height,
        manifest.filter_radius,
        bands,
    )
    .map_err(|error| damaged(&error.to_string()))?;
    Ok(ShardFile {
        path: path.into(),
        manifest,
        bands: film.into_bands(),
    })
}

/// What merging gave: the image, and each shard's cost in shard order.
pub struct MergedRender {
    pub image: Image,
    pub manifest: ShardManifest,
    pub costs: Vec<ShardCost>,
}

/// Merges the shards of one render into its image: every shard of the
/// first's render exactly once, then the film of all their bands resolved.
pub fn merge_shards(mut shards: Vec<ShardFile>) -> Result<MergedRender, ShardError> {
    let Some(reference) = shards.first() else {
        return Err(ShardError::NoShards);
    };
    let reference_path = reference.path.clone();
    let reference_manifest = reference.manifest.clone();
    for shard in &shards[1..] {
        if let Some(difference) = shard.manifest.render_difference(&reference_manifest) {
            return Err(ShardError::Foreign {
                path: shard.path.clone(),
                reference: reference_path,
                difference,
            });
        }
    }
    let count = reference_manifest.shards;
    let mut seen: Vec<Option<&Path>> = vec![None; count as usize];
    for shard in &shards {
        let slot = &mut seen[shard.manifest.shard as usize];
        if let Some(other) = slot {
            return Err(ShardError::Duplicate {
                path: shard.path.clone(),
                other: other.to_path_buf(),
                shard: shard.manifest.shard,
                shards: count,
            });
        }
        *slot = Some(&shard.path);
    }
    let missing: Vec<u32> = (0..count).filter(|&i| seen[i as usize].is_none()).collect();
    if !missing.is_empty() {
        return Err(ShardError::Missing {
            missing,
            shards: count,
            reference: reference_path,
        });
    }
    shards.sort_by_key(|shard| shard.manifest.shard);
    let costs = shards.iter().map(|s| s.manifest.cost.clone()).collect();
    let bands: Vec<BandAccumulators> = shards.into_iter().flat_map(|s| s.bands).collect();
    let film = Film::from_bands(
        reference_manifest.width,
        reference_manifest.height,
        reference_manifest.filter_radius,
        bands,
    )
    .map_err(|error| match error {
        FilmError::Duplicate(_) | FilmError::Shape(_) => ShardError::Damaged {
            path: reference_path.clone(),
            what: error.to_string(),
        },
    })?;
    Ok(MergedRender {
        image: film.resolve(),
        manifest: reference_manifest,
        costs,
    })
}

/// Slowest shard's render time over the mean (1 is perfect balance).
pub fn balance(costs: &[ShardCost]) -> f64 {
    let slowest = costs.iter().map(|c| c.render_seconds).fold(0.0, f64::max);
    let mean = costs.iter().map(|c| c.render_seconds).sum::<f64>() / costs.len().max(1) as f64;
    if mean > 0.0 { slowest / mean } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(shard: u32, shards: u32, width: u32, height: u32) -> ShardManifest {
        ShardManifest {
            texl_version: "0".into(),
            shard,
            shards,
            width,
            height,
            samples_per_pixel: 1,
            filter_radius: 1,
            mode: "trace".into(),
            settings: "s".into(),
            inputs: vec![ManifestInput {
                path: "a.toml".into(),
                hash: "00000000000000ff".into(),
            }],
            cost: ShardCost::default(),
        }
    }

    /// Every band of a `width`×`height` film with radius 1, sums set from
    /// the band and pixel so a misplaced band changes the image.
    fn film_of(selection: ShardSelection, width: u32, height: u32) -> Film {
        let bands = (0..band_count(height))
            .filter(|&band| selection.owns(band))
            .map(|index| {
                let own = 4.min(height - index * 4);
                let rows = own + 2;
                BandAccumulators {
                    index,
                    first_row: index as i64 * 4 - 1,
                    rows,
                    weighted_sums: (0..rows * width)
                        .map(|i| Vec4::new(i as f32 * 0.25, index as f32, 1.0, 0.5 + i as f32))
                        .collect(),
                }
            })
            .collect();
        Film::from_bands(width, height, 1, bands).unwrap()
    }

    #[test]
    fn shards_encode_decode_and_merge_to_the_whole_film() {
        let (width, height) = (5, 27);
        let whole = film_of(ShardSelection { index: 0, count: 1 }, width, height).resolve();
        let shards: Vec<ShardFile> = (0..3)
            .map(|index| {
                let selection = ShardSelection { index, count: 3 };
                let bytes = encode_shard(
                    &manifest(index, 3, width, height),
                    &film_of(selection, width, height),
                )
                .unwrap();
                decode_shard(Path::new(&format!("s{index}")), &bytes).unwrap()
            })
            .collect();
        let merged = merge_shards(shards).unwrap();
        assert_eq!(merged.image, whole);
        assert!(whole.pixels.iter().all(|p| p.x > 0.0));
    }

    #[test]
    fn every_truncation_and_every_flipped_byte_is_refused() {
        let selection = ShardSelection { index: 1, count: 2 };
        let bytes = encode_shard(&manifest(1, 2, 3, 9), &film_of(selection, 3, 9)).unwrap();
        let path = Path::new("s.texlshard");
        assert!(decode_shard(path, &bytes).is_ok());
        for length in 0..bytes.len() {
            assert!(
                decode_shard(path, &bytes[..length]).is_err(),
                "length {length}"
            );
        }
        for at in (0..bytes.len()).step_by(7) {
            let mut damaged = bytes.clone();
            damaged[at] ^= 0x10;
            assert!(decode_shard(path, &damaged).is_err(), "byte {at}");
        }
    }

    #[test]
    fn a_foreign_input_is_named() {
        let mut other = manifest(0, 2, 3, 9);
        other.inputs[0].hash = "00000000000000fe".into();
        let difference = other.render_difference(&manifest(1, 2, 3, 9)).unwrap();
        assert!(
            difference.contains("a.toml has other contents"),
            "{difference}"
        );
        assert_eq!(
            manifest(0, 2, 3, 9).render_difference(&manifest(1, 2, 3, 9)),
            None
        );
    }
}
