//! PTex textures: the split into sub-meshes (the ReplicaSDK's Morton-code chunks, dumped as
//! `habitat/sorted_faces.bin`) and one headerless half-float RGB atlas per sub-mesh, one
//! `tile_size` x `tile_size` tile per quad (docs/replica-format.md 4.1-4.3).

use std::collections::BTreeMap;

use glam::Vec3;

use super::geometry::QuadMesh;

/// Exposure of habitat-sim v0.2.2's PTex shader.
pub const EXPOSURE: f64 = 0.0125;
/// The shader's gamma: display = (texel * exposure) ^ (1 / GAMMA).
pub const GAMMA: f64 = 1.6969;
/// The shader's saturation factor.
pub const SATURATION: f64 = 1.5;

/// Interleaves the low 21 bits of three cell coordinates (x in bit 0, y in bit 1, z in bit 2).
fn morton(cell: [u32; 3]) -> u64 {
    let mut code = 0_u64;
    for bit in 0..21 {
        for (axis, &c) in cell.iter().enumerate() {
            code |= u64::from((c >> bit) & 1) << (3 * bit + axis);
        }
    }
    code
}

/// Bounds of the vertex positions.
fn bounds(positions: &[Vec3]) -> (Vec3, Vec3) {
    positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

/// A split size that cuts the scene into exactly two chunks along its longest axis when the
/// longest axis is clearly longer than the others (every synth room is), else one chunk.
#[must_use]
pub fn choose_split_size(mesh: &QuadMesh) -> f64 {
    let (lo, hi) = bounds(&mesh.positions);
    let mut extents = (hi - lo).as_dvec3().to_array();
    extents.sort_by(f64::total_cmp);
    let [_, middle, longest] = extents;
    let size = (0.6 * longest).max(1.01 * middle);
    // Rounded to centimetres so that parameters.json holds a short number.
    (size * 100.0).ceil() / 100.0
}

/// The ReplicaSDK's split: each vertex gets the cell `trunc((p - min) / split)`, each face the
/// smallest Morton code of its corners, and each distinct code (ascending) is one sub-mesh, its
/// faces in file order. Returns the face indices of every sub-mesh.
#[must_use]
pub fn split_faces(mesh: &QuadMesh, split_size_m: f64) -> Vec<Vec<u32>> {
    if split_size_m <= 0.0 {
        return vec![(0..face_count(mesh)).collect()];
    }
    let (lo, _) = bounds(&mesh.positions);
    let vertex_codes: Vec<u64> = mesh
        .positions
        .iter()
        .map(|&p| {
            let cell = ((p - lo).as_dvec3() / split_size_m).to_array().map(|c| {
                // Cells are small non-negative integers: the scene is a few metres across.
                c.trunc().clamp(0.0, f64::from(0x1F_FFFF_u32)) as u32
            });
            morton(cell)
        })
        .collect();
    let mut chunks: BTreeMap<u64, Vec<u32>> = BTreeMap::new();
    for (face, quad) in mesh.quads.iter().enumerate() {
        let code = quad
            .iter()
            .map(|&v| vertex_codes[v as usize])
            .min()
            .unwrap_or(0);
        let face = u32::try_from(face).expect("the mesh stays below 2^32 faces");
        chunks.entry(code).or_default().push(face);
    }
    chunks.into_values().collect()
}

fn face_count(mesh: &QuadMesh) -> u32 {
    u32::try_from(mesh.quads.len()).expect("the mesh stays below 2^32 faces")
}

/// Side of the square atlas of a sub-mesh of `num_faces` faces: `ceil(sqrt(M))` tiles a row.
#[must_use]
pub fn atlas_dimension(num_faces: usize, tile_size: u32) -> u32 {
    let mut tiles_per_row = (num_faces as f64).sqrt().ceil() as u32;
    while (tiles_per_row as usize) * (tiles_per_row as usize) < num_faces {
        tiles_per_row += 1;
    }
    tiles_per_row.max(1) * tile_size
}

/// The HDR texel that habitat's tone mapping shows as the 8-bit display colour `display`
/// (inverse of exposure, gamma and, approximately, saturation).
#[must_use]
pub fn hdr_from_display(display: [u8; 3]) -> [f64; 3] {
    let linear = display.map(|c| (f64::from(c) / 255.0).powf(GAMMA));
    let p = (0.299 * linear[0] * linear[0]
        + 0.587 * linear[1] * linear[1]
        + 0.114 * linear[2] * linear[2])
        .sqrt();
    linear.map(|c| ((p + (c - p) / SATURATION).max(0.0)) / EXPOSURE)
}

/// The atlas of one sub-mesh: raw little-endian half-float RGB, `dim x dim` texels, tile of face
/// `j` (its position in the block) at `((j % W) * S, (j / W) * S)` with `W = dim / S`. Each tile
/// is the object's colour times the quad's shade times a gentle bump (brightest at the tile's
/// centre, the same value all along its border, so neighbouring tiles join without a seam).
#[must_use]
pub fn build_atlas(
    mesh: &QuadMesh,
    object_colors: &[[u8; 3]],
    block: &[u32],
    tile_size: u32,
) -> Vec<u8> {
    let dim = atlas_dimension(block.len(), tile_size) as usize;
    let tile = tile_size as usize;
    let tiles_per_row = dim / tile;
    let mut bytes = vec![0_u8; dim * dim * 6];
    let half_width = (tile.saturating_sub(1)).max(1) as f64 / 2.0;
    for (j, &face) in block.iter().enumerate() {
        let face = face as usize;
        let id = usize::from(mesh.quad_object_ids[face]);
        let base = hdr_from_display(object_colors.get(id).copied().unwrap_or([128, 128, 128]));
        let shade = f64::from(mesh.quad_shades[face]);
        let origin_x = (j % tiles_per_row) * tile;
        let origin_y = (j / tiles_per_row) * tile;
        for y in 0..tile {
            for x in 0..tile {
                // Chebyshev distance from the centre: 0 at the centre, 1 on the border.
                let edge = ((x as f64 - half_width)
                    .abs()
                    .max((y as f64 - half_width).abs()))
                    / half_width;
                let gradient = 1.06 - 0.12 * edge;
                let offset = 6 * ((origin_y + y) * dim + origin_x + x);
                for (channel, value) in base.iter().enumerate() {
                    // Texel values stay far inside the half-float range (< 100).
                    let texel = half::f16::from_f64(value * shade * gradient);
                    bytes[offset + 2 * channel..offset + 2 * channel + 2]
                        .copy_from_slice(&texel.to_le_bytes());
                }
            }
        }
    }
    bytes
}

/// `habitat/sorted_faces.bin`: `u64` number of sub-meshes, then per sub-mesh a `u64` face count
/// and that many `u32` face indices, little-endian.
#[must_use]
pub fn sorted_faces_bytes(blocks: &[Vec<u32>]) -> Vec<u8> {
    let total: usize = blocks.iter().map(Vec::len).sum();
    let mut bytes = Vec::with_capacity(8 + 8 * blocks.len() + 4 * total);
    bytes.extend_from_slice(&(blocks.len() as u64).to_le_bytes());
    for block in blocks {
        bytes.extend_from_slice(&(block.len() as u64).to_le_bytes());
        for &face in block {
            bytes.extend_from_slice(&face.to_le_bytes());
        }
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves_x_y_z() {
        assert_eq!(morton([0, 0, 0]), 0);
        assert_eq!(morton([1, 0, 0]), 1);
        assert_eq!(morton([0, 1, 0]), 2);
        assert_eq!(morton([0, 0, 1]), 4);
        // x = 0b11 -> bits 0 and 3.
        assert_eq!(morton([3, 0, 0]), 0b1001);
        assert_eq!(morton([1, 1, 1]), 0b111);
    }

    #[test]
    fn hdr_texels_invert_habitats_tone_mapping() {
        // Expected values from python3: (c / 255) ** 1.6969 / 0.0125, greys are unchanged by the
        // saturation step; the colour is desaturated by 1/1.5 around
        // P = sqrt(0.299 r^2 + 0.587 g^2 + 0.114 b^2) first.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b.max(1.0);
        let grey = hdr_from_display([128, 128, 128]);
        assert!(
            grey.iter().all(|&v| close(v, 24.840_283_740_854_336)),
            "{grey:?}"
        );
        let white = hdr_from_display([255, 255, 255]);
        assert!(white.iter().all(|&v| close(v, 80.0)), "{white:?}");
        let colour = hdr_from_display([200, 100, 50]);
        let expected = [
            45.848_614_593_143_36,
            21.426_501_994_922_09,
            13.893_546_014_717_828,
        ];
        for (v, e) in colour.iter().zip(expected) {
            assert!((v - e).abs() < 1e-9, "{colour:?}");
        }
    }

    #[test]
    fn atlas_dimension_fits_every_tile() {
        for (faces, tile, dim) in [
            (1, 8, 8),
            (4, 8, 16),
            (5, 8, 24),
            (100, 4, 40),
            (101, 4, 44),
        ] {
            assert_eq!(atlas_dimension(faces, tile), dim, "{faces} faces");
        }
    }

    #[test]
    fn sorted_faces_layout() {
        let bytes = sorted_faces_bytes(&[vec![2, 0], vec![1]]);
        let mut expected = Vec::new();
        expected.extend_from_slice(&2_u64.to_le_bytes());
        expected.extend_from_slice(&2_u64.to_le_bytes());
        expected.extend_from_slice(&2_u32.to_le_bytes());
        expected.extend_from_slice(&0_u32.to_le_bytes());
        expected.extend_from_slice(&1_u64.to_le_bytes());
        expected.extend_from_slice(&1_u32.to_le_bytes());
        assert_eq!(bytes, expected);
    }
}
