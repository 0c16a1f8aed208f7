//! PTex colour data on the CPU: `textures/parameters.json`, the `<i>-color-ptex.hdr` atlases,
//! `habitat/sorted_faces.bin`, the per-sub-mesh adjacency table, and a CPU reference of the
//! neighbour-aware bilinear fetch and habitat-sim's tone mapping (the oracle of the GPU shader).
//!
//! Everything follows `docs/replica-format.md` section 4:
//! - a sub-mesh `i` is textured by atlas `i`; the face id `j` of a quad is its position in its
//!   `sorted_faces.bin` block (or its file index when `splitSize == 0`, one sub-mesh);
//! - face `j` owns the `S x S` tile at `((j mod W) S, (j div W) S)`, `W = dim div S`;
//! - inside a quad, corner 0..3 have uv (0,0), (1,0), (1,1), (0,1) and the local texel coordinate
//!   is `uv S`;
//! - the fetch filters bilinearly at `uv S - 0.5`, reading texels outside the tile from the
//!   neighbouring face (adjacency table with rotations), then clamps to the tile;
//! - tone mapping: exposure, saturation, clamp at 0, `pow(c, 1 / 1.6969)`, 8-bit UNORM.

mod adjacency;
mod error;
mod files;

pub use adjacency::{
    ADJACENCY_INVALID, ADJACENCY_ROTATION_SHIFT, ResolvedTexel, build_adjacency, resolve_texel,
    rotate_texel,
};
pub use error::PtexError;
pub use files::{PtexAtlas, PtexParameters, parse_sorted_faces, read_sorted_faces};

use std::path::Path;

use glam::Vec3;

use crate::CpuMesh;
/// Tone mapping of filtered PTex texels (`docs/replica-format.md` 4.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneMapping {
    /// Multiplier applied to the texel.
    pub exposure: f32,
    /// Exponent of the final `pow` (1 / gamma).
    pub gamma_exponent: f32,
    /// Saturation factor around the luminance-like `P`.
    pub saturation: f32,
}

impl ToneMapping {
    /// habitat-sim v0.2.2, which produced the ReplicaSSG frames.
    pub const HABITAT: Self = Self {
        exposure: 0.0125,
        gamma_exponent: 1.0 / 1.6969,
        saturation: 1.5,
    };
    /// The ReplicaSDK viewer with `.hdr` atlases.
    pub const REPLICA_SDK: Self = Self {
        exposure: 0.025,
        gamma_exponent: 1.0 / 1.6969,
        saturation: 1.5,
    };

    /// Tone-maps a filtered texel to linear [0, 1]-clamped RGB, as written to the UNORM target.
    #[must_use]
    pub fn apply(&self, texel: [f32; 3]) -> [f32; 3] {
        let [r, g, b] = texel.map(|c| c * self.exposure);
        let p = (0.299 * r * r + 0.587 * g * g + 0.114 * b * b).sqrt();
        [r, g, b].map(|c| {
            let saturated = p + (c - p) * self.saturation;
            if saturated > 0.0 {
                saturated.powf(self.gamma_exponent).min(1.0)
            } else {
                0.0
            }
        })
    }

    /// Tone-maps and converts to 8 bit (round to nearest, as a UNORM target stores it).
    #[must_use]
    pub fn apply_unorm8(&self, texel: [f32; 3]) -> [u8; 3] {
        self.apply(texel).map(|c| (c * 255.0).round() as u8)
    }
}

impl Default for ToneMapping {
    fn default() -> Self {
        Self::HABITAT
    }
}

/// One sub-mesh: its faces (quad indices of `mesh.ply`, in atlas order), adjacency and atlas.
#[derive(Clone, Debug, PartialEq)]
pub struct PtexSubMesh {
    /// `faces[j]` = index into [`PtexScene::quads`] of face id `j`.
    pub faces: Vec<u32>,
    /// `4 * faces.len()` packed entries, see [`build_adjacency`].
    pub adjacency: Vec<u32>,
    /// The texture atlas of this sub-mesh.
    pub atlas: PtexAtlas,
}

impl PtexSubMesh {
    /// Tiles per atlas row (`W = dim div S`).
    #[must_use]
    pub fn tiles_per_row(&self, tile_size: u32) -> u32 {
        self.atlas.dim() / tile_size.max(1)
    }
}

/// The PTex colour source of a scene: `mesh.ply` quads, tile size, and the sub-meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct PtexScene {
    /// Vertex positions of `mesh.ply` (Replica world, metres).
    pub positions: Vec<Vec3>,
    /// Quads of `mesh.ply` as vertex indices, corners in file order.
    pub quads: Vec<[u32; 4]>,
    /// Texels per quad edge.
    pub tile_size: u32,
    /// Sub-meshes in atlas order.
    pub sub_meshes: Vec<PtexSubMesh>,
}
impl PtexScene {
    /// True when `scene_dir` has the files PTex colour needs (`textures/parameters.json`,
    /// `textures/0-color-ptex.hdr` and `habitat/sorted_faces.bin`).
    #[must_use]
    pub fn is_available(scene_dir: &Path) -> bool {
        scene_dir.join("textures/parameters.json").is_file()
            && scene_dir.join("textures/0-color-ptex.hdr").is_file()
            && scene_dir.join("habitat/sorted_faces.bin").is_file()
    }

    /// Loads the PTex data of a Replica scene folder, for `mesh` = its loaded `mesh.ply`.
    ///
    /// Reads `textures/parameters.json`; when `splitSize > 0` the sub-meshes come from
    /// `habitat/sorted_faces.bin`, otherwise there is one sub-mesh in file order. Atlas `i` is
    /// `textures/<i>-color-ptex.hdr`.
    ///
    /// # Errors
    /// Any [`PtexError`]: missing or malformed files, a mesh that is not quads, blocks that do not
    /// cover the faces exactly once, atlases too small for their faces.
    pub fn load(scene_dir: &Path, mesh: &CpuMesh) -> Result<Self, PtexError> {
        let params = PtexParameters::read(&scene_dir.join("textures/parameters.json"))?;
        let quads = quads_from_mesh(mesh)?;
        let blocks = if params.split_size_meters > 0.0 {
            read_sorted_faces(&scene_dir.join("habitat/sorted_faces.bin"))?
        } else {
            vec![(0..quads.len() as u32).collect()]
        };
        let atlases = (0..blocks.len())
            .map(|i| PtexAtlas::read(&scene_dir.join(format!("textures/{i}-color-ptex.hdr"))))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(
            mesh.positions.clone(),
            quads,
            params.tile_size,
            blocks,
            atlases,
        )
    }

    /// Assembles and validates a PTex scene and builds the adjacency tables.
    ///
    /// # Errors
    /// Out-of-range vertex indices, blocks that do not list every quad exactly once, an atlas
    /// count different from the block count, or an atlas with fewer tiles than faces.
    pub fn new(
        positions: Vec<Vec3>,
        quads: Vec<[u32; 4]>,
        tile_size: u32,
        blocks: Vec<Vec<u32>>,
        atlases: Vec<PtexAtlas>,
    ) -> Result<Self, PtexError> {
        for (quad, corners) in quads.iter().enumerate() {
            if let Some(&index) = corners.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(PtexError::VertexIndex {
                    quad,
                    index,
                    num_vertices: positions.len(),
                });
            }
        }
        if atlases.len() != blocks.len() {
            return Err(PtexError::AtlasCount {
                num_atlases: atlases.len(),
                num_sub_meshes: blocks.len(),
            });
        }
        let num_listed: u64 = blocks.iter().map(|b| b.len() as u64).sum();
        if num_listed != quads.len() as u64 {
            return Err(PtexError::SortedFacesCount {
                num_listed,
                num_faces: quads.len(),
            });
        }
        let mut seen = vec![false; quads.len()];
        for (block_index, block) in blocks.iter().enumerate() {
            for (position, &face) in block.iter().enumerate() {
                let face_error = |problem| PtexError::SortedFacesFace {
                    block: block_index,
                    position,
                    face,
                    problem,
                    num_faces: quads.len(),
                };
                let Some(slot) = seen.get_mut(face as usize) else {
                    return Err(face_error("is out of range"));
                };
                if *slot {
                    return Err(face_error("is listed twice"));
                }
                *slot = true;
            }
        }
        let tile = tile_size.max(1);
        let sub_meshes = blocks
            .into_iter()
            .zip(atlases)
            .enumerate()
            .map(|(sub_mesh, (faces, atlas))| {
                let per_side = u64::from(atlas.dim() / tile);
                let num_tiles = per_side * per_side;
                if num_tiles < faces.len() as u64 {
                    return Err(PtexError::AtlasTooSmall {
                        sub_mesh,
                        dim: atlas.dim(),
                        tile_size,
                        num_tiles,
                        num_faces: faces.len(),
                    });
                }
                let adjacency = build_adjacency(&quads, &faces);
                Ok(PtexSubMesh {
                    faces,
                    adjacency,
                    atlas,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            positions,
            quads,
            tile_size: tile,
            sub_meshes,
        })
    }

    /// The atlas texel of sub-mesh `sub_mesh`, face `face`, integer tile texel (x, y), with the
    /// neighbour-aware addressing and the final clamp. Out-of-range sub-meshes give black.
    #[must_use]
    pub fn fetch_texel(&self, sub_mesh: usize, face: u32, x: i32, y: i32) -> [f32; 3] {
        let Some(sub) = self.sub_meshes.get(sub_mesh) else {
            return [0.0; 3];
        };
        let s = self.tile_size as i32;
        let r = resolve_texel(&sub.adjacency, face, x, y, s);
        let x = r.x.clamp(0, s - 1) as u32;
        let y = r.y.clamp(0, s - 1) as u32;
        let w = sub.tiles_per_row(self.tile_size).max(1);
        let origin_x = (r.face % w) * self.tile_size;
        let origin_y = (r.face / w) * self.tile_size;
        sub.atlas.texel(origin_x + x, origin_y + y)
    }

    /// Bilinear neighbour-aware sample at quad uv `uv` (corner 0 = (0,0), 1 = (1,0), 2 = (1,1),
    /// 3 = (0,1)) of face `face` of sub-mesh `sub_mesh`, before tone mapping.
    #[must_use]
    pub fn sample(&self, sub_mesh: usize, face: u32, uv: [f32; 2]) -> [f32; 3] {
        let s = self.tile_size as f32;
        let qx = uv[0] * s - 0.5;
        let qy = uv[1] * s - 0.5;
        let ix = qx.floor();
        let iy = qy.floor();
        let fx = qx - ix;
        let fy = qy - iy;
        let (ix, iy) = (ix as i32, iy as i32);
        let t00 = self.fetch_texel(sub_mesh, face, ix, iy);
        let t10 = self.fetch_texel(sub_mesh, face, ix + 1, iy);
        let t01 = self.fetch_texel(sub_mesh, face, ix, iy + 1);
        let t11 = self.fetch_texel(sub_mesh, face, ix + 1, iy + 1);
        let mix = |a: f32, b: f32, t: f32| a * (1.0 - t) + b * t;
        std::array::from_fn(|c| mix(mix(t00[c], t10[c], fx), mix(t01[c], t11[c], fx), fy))
    }

    /// Sample and tone-map to 8-bit RGB: the CPU reference of one PTex pixel.
    #[must_use]
    pub fn shade(&self, sub_mesh: usize, face: u32, uv: [f32; 2], tone: &ToneMapping) -> [u8; 3] {
        tone.apply_unorm8(self.sample(sub_mesh, face, uv))
    }

    /// Number of quads.
    #[must_use]
    pub fn num_quads(&self) -> usize {
        self.quads.len()
    }

    /// The order both renderers draw the faces of sub-mesh `sub` in: face ids `j` (positions
    /// in [`PtexSubMesh::faces`]) in Morton order of the quad centroids
    /// ([`crate::spatial::spatial_order`]).
    #[must_use]
    pub fn drawing_order(&self, sub: &PtexSubMesh) -> Vec<u32> {
        let centroids: Vec<Vec3> = sub
            .faces
            .iter()
            .map(|&f| {
                self.quads[f as usize]
                    .iter()
                    .map(|&v| self.positions[v as usize])
                    .sum::<Vec3>()
                    / 4.0
            })
            .collect();
        crate::spatial::spatial_order(&centroids)
    }
}

/// Recovers the quads of a mesh loaded from a quad PLY: triangles `2k` = (v0, v1, v2) and
/// `2k + 1` = (v0, v2, v3) of source face `k` give quad (v0, v1, v2, v3).
///
/// # Errors
/// [`PtexError::NotQuads`] when a face does not have exactly that pair of triangles.
pub fn quads_from_mesh(mesh: &CpuMesh) -> Result<Vec<[u32; 4]>, PtexError> {
    let num_faces = mesh.num_source_faces as usize;
    if mesh.triangles.len() != 2 * num_faces {
        return Err(PtexError::NotQuads {
            face: mesh.triangles.len() / 2,
            problem: "the mesh does not have exactly two triangles per source face",
        });
    }
    let mut quads = Vec::with_capacity(num_faces);
    for face in 0..num_faces {
        let (a, b) = (&mesh.triangles[2 * face], &mesh.triangles[2 * face + 1]);
        let sources = (
            mesh.triangle_source_faces.get(2 * face).copied(),
            mesh.triangle_source_faces.get(2 * face + 1).copied(),
        );
        if sources != (Some(face as u32), Some(face as u32)) {
            return Err(PtexError::NotQuads {
                face,
                problem: "triangles 2k and 2k+1 do not both come from source face k",
            });
        }
        if a[0] != b[0] || a[2] != b[1] {
            return Err(PtexError::NotQuads {
                face,
                problem: "triangles are not (v0, v1, v2) and (v0, v2, v3)",
            });
        }
        quads.push([a[0], a[1], a[2], b[2]]);
    }
    Ok(quads)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit quads side by side sharing the edge (1, 4):
    /// ```text
    /// 3---4---5
    /// | A | B |
    /// 0---1---2
    /// ```
    /// A = (0, 1, 4, 3): its edge 1 runs 1 -> 4. B = (4, 5, 2, 1) (rotated start): its edge 3
    /// runs 1 -> 4. rot(A, edge 1) = (1 - 3 + 2) & 3 = 0, rot(B, edge 3) = (3 - 1 + 2) & 3 = 0.
    #[test]
    fn adjacency_of_two_quads_by_hand() {
        let quads = vec![[0, 1, 4, 3], [4, 5, 2, 1]];
        let adjacency = build_adjacency(&quads, &[0, 1]);
        let inv = ADJACENCY_INVALID;
        assert_eq!(adjacency, vec![inv, 1, inv, inv, inv, inv, inv, 0]);
        // Reversed block order: local ids swap.
        let adjacency = build_adjacency(&quads, &[1, 0]);
        assert_eq!(adjacency, vec![inv, inv, inv, 1, inv, 0, inv, inv]);
    }

    /// B = (2, 1, 4, 5): its edge 1 runs 1 -> 4, so A's edge 1 meets B's edge 1:
    /// rot = (1 - 1 + 2) & 3 = 2 both ways.
    #[test]
    fn adjacency_rotation_by_hand() {
        let quads = vec![[0, 1, 4, 3], [2, 1, 4, 5]];
        let adjacency = build_adjacency(&quads, &[0, 1]);
        let inv = ADJACENCY_INVALID;
        assert_eq!(
            adjacency,
            vec![inv, (2 << 30) | 1, inv, inv, inv, 2 << 30, inv, inv]
        );
    }

    /// Three faces on one edge (1, 4): each takes the last other face in block order, rot 0.
    #[test]
    fn adjacency_non_manifold_takes_last_other_face() {
        let quads = vec![[0, 1, 4, 3], [4, 5, 2, 1], [1, 4, 7, 6]];
        let adjacency = build_adjacency(&quads, &[0, 1, 2]);
        let inv = ADJACENCY_INVALID;
        assert_eq!(adjacency[1], 2); // A edge 1 -> last other = face 2
        assert_eq!(adjacency[4 + 3], 2); // B edge 3 -> face 2
        assert_eq!(adjacency[8], 1); // C edge 0 (1 -> 4) -> last other = face 1
        assert_eq!(adjacency[8 + 1], inv);
    }

    #[test]
    fn rotation_formulas_from_the_spec() {
        // S = 4: rot 1 (x, y) -> (y, 3 - x); rot 2 -> (3 - x, 3 - y); rot 3 -> (3 - y, x).
        assert_eq!(rotate_texel(1, 2, 0, 4), (1, 2));
        assert_eq!(rotate_texel(1, 2, 1, 4), (2, 2));
        assert_eq!(rotate_texel(1, 2, 2, 4), (2, 1));
        assert_eq!(rotate_texel(1, 2, 3, 4), (1, 1));
    }

    #[test]
    fn resolve_edges_and_corners_by_hand() {
        // S = 4. Face 0's edge 1 -> face 1 with rot 2; face 0's edge 0 -> face 2 rot 0;
        // face 2's edge 1 -> face 3 rot 1; face 2's edge 3 missing.
        let inv = ADJACENCY_INVALID;
        let adjacency = vec![
            2,
            (2 << 30) | 1,
            inv,
            inv, // face 0
            inv,
            inv,
            inv,
            inv, // face 1
            inv,
            (1 << 30) | 3,
            inv,
            inv, // face 2
            inv,
            inv,
            inv,
            inv, // face 3
        ];
        let r = |x, y| resolve_texel(&adjacency, 0, x, y, 4);
        // Inside: unchanged.
        assert_eq!(
            r(2, 3),
            ResolvedTexel {
                face: 0,
                x: 2,
                y: 3
            }
        );
        // x = 4 crosses edge 1: x - 4 = 0, rot 2: (3 - 0, 3 - 1) = (3, 2) on face 1.
        assert_eq!(
            r(4, 1),
            ResolvedTexel {
                face: 1,
                x: 3,
                y: 2
            }
        );
        // y = -1 crosses edge 0: y + 4 = 3, rot 0 on face 2.
        assert_eq!(
            r(1, -1),
            ResolvedTexel {
                face: 2,
                x: 1,
                y: 3
            }
        );
        // Corner (4, -1): edge 0 -> face 2 (rot 0), y = 3, x = 0; second edge (1 - 0) & 3 = 1
        // of face 2 -> face 3 with rot 1: (x, y) = (0, 3) -> (3, 3 - 0) = (3, 3).
        assert_eq!(
            r(4, -1),
            ResolvedTexel {
                face: 3,
                x: 3,
                y: 3
            }
        );
        // Corner (-1, -1): edge 0 -> face 2, y = 3, x = 3; second edge (3 - 0) & 3 = 3 of face 2
        // is missing: quirk, the original face with the shifted p.
        assert_eq!(
            r(-1, -1),
            ResolvedTexel {
                face: 0,
                x: 3,
                y: 3
            }
        );
        // y = 4 crosses edge 2, missing: unchanged (no fall-back to the x edges).
        assert_eq!(
            r(5, 4),
            ResolvedTexel {
                face: 0,
                x: 5,
                y: 4
            }
        );
        // x = -1 on face 0 crosses edge 3, missing: unchanged.
        assert_eq!(
            r(-1, 2),
            ResolvedTexel {
                face: 0,
                x: -1,
                y: 2
            }
        );
    }

    #[test]
    fn tone_mapping_by_hand() {
        // texel (80, 80, 80) * 0.0125 = 1 -> grey stays grey (P = 1), pow(1, g) = 1 -> 255.
        assert_eq!(
            ToneMapping::HABITAT.apply_unorm8([80.0, 80.0, 80.0]),
            [255, 255, 255]
        );
        // texel (20, 20, 20) -> 0.25 grey; 0.25^(1/1.6969) = 0.441723... -> 112.64 -> 113
        // (python3: round(0.25 ** (1 / 1.6969) * 255) = 113).
        assert_eq!(
            ToneMapping::HABITAT.apply_unorm8([20.0, 20.0, 20.0]),
            [113, 113, 113]
        );
        // texel (40, 0, 0) -> (0.5, 0, 0); P = sqrt(0.299 * 0.25) = 0.273404;
        // r = P + (0.5 - P) 1.5 = 0.613298; g = b = P - 1.5 P < 0 -> 0.
        // python3: P=(0.299*.25)**.5; r=P+(0.5-P)*1.5; r**(1/1.6969)*255 = 191.167 -> 191.
        assert_eq!(
            ToneMapping::HABITAT.apply_unorm8([40.0, 0.0, 0.0]),
            [191, 0, 0]
        );
    }

    #[test]
    fn sorted_faces_parse_and_truncation() {
        let mut bytes = Vec::new();
        bytes.extend_from_slice(&2u64.to_le_bytes());
        bytes.extend_from_slice(&2u64.to_le_bytes());
        bytes.extend_from_slice(&3u32.to_le_bytes());
        bytes.extend_from_slice(&1u32.to_le_bytes());
        bytes.extend_from_slice(&1u64.to_le_bytes());
        bytes.extend_from_slice(&0u32.to_le_bytes());
        let blocks = parse_sorted_faces(&bytes, Path::new("x.bin")).unwrap();
        assert_eq!(blocks, vec![vec![3, 1], vec![0]]);
        let err = parse_sorted_faces(&bytes[..bytes.len() - 1], Path::new("x.bin")).unwrap_err();
        assert!(err.to_string().contains("u32 face indices"), "{err}");
    }

    #[test]
    fn parameters_parse_and_errors() {
        let p = PtexParameters::parse(
            r#"{"splitSize": 1.5, "tileSize": 16, "other": 1}"#,
            Path::new("p.json"),
        )
        .unwrap();
        assert_eq!(
            p,
            PtexParameters {
                split_size_meters: 1.5,
                tile_size: 16
            }
        );
        let err = PtexParameters::parse(r#"{"splitSize": 1.5}"#, Path::new("p.json")).unwrap_err();
        assert!(err.to_string().contains("tileSize"), "{err}");
        let err = PtexParameters::parse("{", Path::new("p.json")).unwrap_err();
        assert!(err.to_string().contains("line 1"), "{err}");
    }

    #[test]
    fn atlas_read_checks_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("0-color-ptex.hdr");
        // 2 x 2 texels; texel (1, 0) = (1.0, 2.0, -0.5).
        let mut halves = [0u16; 12];
        halves[3..6].copy_from_slice(&[0x3C00, 0x4000, 0xB800]);
        let bytes: Vec<u8> = halves.iter().flat_map(|h| h.to_le_bytes()).collect();
        std::fs::write(&path, &bytes).unwrap();
        let atlas = PtexAtlas::read(&path).unwrap();
        assert_eq!(atlas.dim(), 2);
        assert_eq!(atlas.texel(1, 0), [1.0, 2.0, -0.5]);
        std::fs::write(&path, &bytes[..18]).unwrap();
        assert!(matches!(
            PtexAtlas::read(&path),
            Err(PtexError::AtlasSize { .. })
        ));
    }

    fn two_quad_mesh() -> CpuMesh {
        CpuMesh {
            positions: vec![Vec3::ZERO; 6],
            normals: vec![Vec3::Z; 6],
            colors: vec![[0; 3]; 6],
            triangles: vec![[0, 1, 4], [0, 4, 3], [4, 5, 2], [4, 2, 1]],
            triangle_instance_ids: vec![0; 4],
            triangle_source_faces: vec![0, 0, 1, 1],
            num_source_faces: 2,
        }
    }

    #[test]
    fn load_reads_a_scene_folder() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("textures")).unwrap();
        std::fs::create_dir_all(dir.path().join("habitat")).unwrap();
        std::fs::write(
            dir.path().join("textures/parameters.json"),
            r#"{"splitSize": 2.0, "tileSize": 1}"#,
        )
        .unwrap();
        // Two sub-meshes: block 0 = [face 1], block 1 = [face 0].
        let mut sorted = Vec::new();
        sorted.extend_from_slice(&2u64.to_le_bytes());
        for face in [1u32, 0] {
            sorted.extend_from_slice(&1u64.to_le_bytes());
            sorted.extend_from_slice(&face.to_le_bytes());
        }
        std::fs::write(dir.path().join("habitat/sorted_faces.bin"), &sorted).unwrap();
        assert!(!PtexScene::is_available(dir.path()));
        for (i, value) in [(0, 0x3C00u16), (1, 0x4000)] {
            let bytes: Vec<u8> = [value; 3].iter().flat_map(|h| h.to_le_bytes()).collect();
            std::fs::write(
                dir.path().join(format!("textures/{i}-color-ptex.hdr")),
                bytes,
            )
            .unwrap();
        }
        assert!(PtexScene::is_available(dir.path()));
        let scene = PtexScene::load(dir.path(), &two_quad_mesh()).unwrap();
        assert_eq!(scene.quads, vec![[0, 1, 4, 3], [4, 5, 2, 1]]);
        assert_eq!(scene.sub_meshes.len(), 2);
        assert_eq!(scene.sub_meshes[0].faces, vec![1]);
        // Faces in different sub-meshes are never neighbours.
        assert_eq!(scene.sub_meshes[0].adjacency, vec![ADJACENCY_INVALID; 4]);
        assert_eq!(scene.sample(0, 0, [0.5, 0.5]), [1.0; 3]);
        assert_eq!(scene.sample(1, 0, [0.9, 0.1]), [2.0; 3]);
        // splitSize 0: one sub-mesh in file order, sorted_faces.bin ignored; atlas 0 is 1 x 1,
        // too small for two faces.
        std::fs::write(
            dir.path().join("textures/parameters.json"),
            r#"{"splitSize": 0, "tileSize": 1}"#,
        )
        .unwrap();
        let err = PtexScene::load(dir.path(), &two_quad_mesh()).unwrap_err();
        assert!(
            matches!(err, PtexError::AtlasTooSmall { num_faces: 2, .. }),
            "{err}"
        );
    }

    #[test]
    fn quads_from_mesh_rejects_triangle_soups() {
        let mut mesh = two_quad_mesh();
        mesh.triangles[3] = [4, 1, 2];
        let err = quads_from_mesh(&mesh).unwrap_err();
        assert!(matches!(err, PtexError::NotQuads { face: 1, .. }), "{err}");
    }

    #[test]
    fn scene_validation_rejects_duplicates() {
        let positions = vec![Vec3::ZERO; 6];
        let quads = vec![[0, 1, 4, 3], [4, 5, 2, 1]];
        let atlas = || PtexAtlas::from_halves(2, vec![0; 12]).unwrap();
        let err = PtexScene::new(
            positions.clone(),
            quads.clone(),
            1,
            vec![vec![0, 0]],
            vec![atlas()],
        )
        .unwrap_err();
        assert!(err.to_string().contains("listed twice"), "{err}");
        let err = PtexScene::new(positions, quads, 2, vec![vec![0, 1]], vec![atlas()]).unwrap_err();
        assert!(
            matches!(err, PtexError::AtlasTooSmall { num_tiles: 1, .. }),
            "{err}"
        );
    }
}
