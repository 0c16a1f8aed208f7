//! The PTex files: `textures/parameters.json`, the `<i>-color-ptex.hdr` atlases and
//! `habitat/sorted_faces.bin` (`docs/replica-format.md` section 4).

use std::path::Path;

use half::f16;

use super::error::{PtexError, io_error};

/// The two keys of `textures/parameters.json` that the renderers read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PtexParameters {
    /// `splitSize`: sub-mesh grid cell size in metres; 0 means one sub-mesh in file order.
    pub split_size_meters: f64,
    /// `tileSize`: texels per quad edge.
    pub tile_size: u32,
}

impl PtexParameters {
    /// Reads `textures/parameters.json`.
    ///
    /// # Errors
    /// IO errors, invalid JSON, a missing `splitSize` (number >= 0) or `tileSize` (integer > 0).
    pub fn read(path: &Path) -> Result<Self, PtexError> {
        let text = std::fs::read_to_string(path).map_err(io_error(path))?;
        Self::parse(&text, path)
    }

    /// Parses the text of `parameters.json`; `path` is only used in error messages.
    ///
    /// # Errors
    /// As [`PtexParameters::read`].
    pub fn parse(text: &str, path: &Path) -> Result<Self, PtexError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| PtexError::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
            path: path.to_path_buf(),
        })?;
        let split_size_meters = value
            .get("splitSize")
            .and_then(serde_json::Value::as_f64)
            .filter(|s| s.is_finite() && *s >= 0.0)
            .ok_or_else(|| PtexError::Parameter {
                key: "splitSize",
                expected: "a number >= 0 (metres)",
                path: path.to_path_buf(),
            })?;
        let tile_size = value
            .get("tileSize")
            .and_then(|v| {
                v.as_u64().or_else(|| {
                    // Accept `16.0`, written by some JSON writers.
                    v.as_f64()
                        .filter(|f| f.fract() == 0.0 && *f >= 1.0 && *f <= 65536.0)
                        .map(|f| f as u64)
                })
            })
            .filter(|s| (1..=65536).contains(s))
            .and_then(|s| u32::try_from(s).ok())
            .ok_or_else(|| PtexError::Parameter {
                key: "tileSize",
                expected: "an integer in 1..=65536 (texels per quad edge)",
                path: path.to_path_buf(),
            })?;
        Ok(Self {
            split_size_meters,
            tile_size,
        })
    }
}

/// One square atlas: `dim x dim` RGB texels stored as IEEE half floats (their bit patterns).
#[derive(Clone, Debug, PartialEq)]
pub struct PtexAtlas {
    dim: u32,
    /// `3 * dim * dim` half-float bit patterns, row-major, RGB interleaved, row 0 = atlas y 0.
    halves: Vec<u16>,
}

impl PtexAtlas {
    /// Reads a headerless `<i>-color-ptex.hdr` (little-endian RGB binary16, 6 bytes per texel).
    ///
    /// # Errors
    /// IO errors, or a size that is not `dim^2 * 6` bytes.
    pub fn read(path: &Path) -> Result<Self, PtexError> {
        let bytes = std::fs::read(path).map_err(io_error(path))?;
        let num_bytes = bytes.len() as u64;
        let size_error = || PtexError::AtlasSize {
            num_bytes,
            path: path.to_path_buf(),
        };
        let dim = dim_from_texel_count(num_bytes / 6)
            .filter(|_| num_bytes.is_multiple_of(6))
            .ok_or_else(size_error)?;
        let halves = bytes
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
            .collect();
        Ok(Self { dim, halves })
    }

    /// An atlas from half-float bit patterns (`3 * dim * dim` of them, RGB interleaved).
    /// Returns `None` when the length does not match.
    #[must_use]
    pub fn from_halves(dim: u32, halves: Vec<u16>) -> Option<Self> {
        let expected = 3 * u64::from(dim) * u64::from(dim);
        (halves.len() as u64 == expected).then_some(Self { dim, halves })
    }

    /// Side length in texels.
    #[must_use]
    pub fn dim(&self) -> u32 {
        self.dim
    }

    /// The half-float bit patterns, RGB interleaved, row-major.
    #[must_use]
    pub fn halves(&self) -> &[u16] {
        &self.halves
    }

    /// The RGB half-float bit patterns of texel (x, y). Panics are impossible for in-range
    /// coordinates; out-of-range coordinates return zeros.
    #[must_use]
    pub fn texel_bits(&self, x: u32, y: u32) -> [u16; 3] {
        if x >= self.dim || y >= self.dim {
            return [0; 3];
        }
        let i = 3 * (y as usize * self.dim as usize + x as usize);
        match self.halves.get(i..i + 3) {
            Some(t) => [t[0], t[1], t[2]],
            None => [0; 3],
        }
    }

    /// Texel (x, y) as f32 RGB.
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> [f32; 3] {
        self.texel_bits(x, y).map(|h| f16::from_bits(h).to_f32())
    }
}

fn dim_from_texel_count(num_texels: u64) -> Option<u32> {
    let dim = (num_texels as f64).sqrt().round() as u64;
    (dim * dim == num_texels && dim > 0)
        .then(|| u32::try_from(dim).ok())
        .flatten()
}

/// Reads `habitat/sorted_faces.bin`: `u64` block count, then per block a `u64` face count and
/// that many `u32` face indices into `mesh.ply` (all little-endian).
///
/// # Errors
/// IO errors or a truncated file. Face indices are checked later against the mesh
/// ([`PtexScene::new`](super::PtexScene::new)).
pub fn read_sorted_faces(path: &Path) -> Result<Vec<Vec<u32>>, PtexError> {
    let bytes = std::fs::read(path).map_err(io_error(path))?;
    parse_sorted_faces(&bytes, path)
}

/// Parses the bytes of `sorted_faces.bin`; `path` is only used in error messages.
///
/// # Errors
/// A truncated file, or counts too large for the file.
pub fn parse_sorted_faces(bytes: &[u8], path: &Path) -> Result<Vec<Vec<u32>>, PtexError> {
    let num_bytes = bytes.len() as u64;
    let truncated = |offset: usize, expected: &'static str| PtexError::SortedFacesTruncated {
        offset: offset as u64,
        expected,
        num_bytes,
        path: path.to_path_buf(),
    };
    let read_u64 = |offset: usize, expected: &'static str| -> Result<u64, PtexError> {
        bytes
            .get(offset..offset + 8)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
            .ok_or_else(|| truncated(offset, expected))
    };
    let num_blocks = read_u64(0, "u64 number of sub-meshes")?;
    // Every block needs at least 8 bytes: a count larger than that is a corrupt file.
    if num_blocks > num_bytes / 8 {
        return Err(truncated(8, "a u64 face count per sub-mesh"));
    }
    let mut blocks = Vec::with_capacity(num_blocks as usize);
    let mut offset = 8usize;
    for _ in 0..num_blocks {
        let num_faces = read_u64(offset, "u64 face count of a sub-mesh")?;
        offset += 8;
        let end = num_faces
            .checked_mul(4)
            .and_then(|n| n.checked_add(offset as u64))
            .filter(|end| *end <= num_bytes)
            .ok_or_else(|| truncated(offset, "u32 face indices of a sub-mesh"))?;
        let end = end as usize;
        let block = bytes[offset..end]
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        blocks.push(block);
        offset = end;
    }
    Ok(blocks)
}
