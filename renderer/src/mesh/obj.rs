//! Wavefront OBJ loading into [`CpuMesh`] (tobj).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::cpu_mesh::vertex_normals;
use super::{CpuMesh, MeshError};

/// The sidecar path of an OBJ file: `<file>.instances.json`.
pub fn obj_sidecar_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".instances.json");
    PathBuf::from(name)
}

fn unit_to_u8(v: f32) -> u8 {
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped to 0..=255"
    )]
    let byte = (f64::from(v).clamp(0.0, 1.0) * 255.0).round() as u8;
    byte
}

fn read_sidecar(path: &Path) -> Result<Option<BTreeMap<String, u32>>, MeshError> {
    let sidecar = obj_sidecar_path(path);
    let bytes = match std::fs::read(&sidecar) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(MeshError::Io {
                action: "read",
                source,
                path: sidecar,
            });
        }
    };
    serde_json::from_slice(&bytes)
        .map(Some)
        .map_err(|e| MeshError::ObjSidecar {
            message: e.to_string(),
            path: sidecar,
        })
}

/// Loads an OBJ file.
///
/// - One instance per object/group (`o` / `g`, as tobj splits the file into models). Polygons
///   are fan-triangulated (v0, vi, vi+1); `triangle_source_faces` index the file's polygons
///   across all models in file order.
/// - Instance ids come from the sidecar `<file>.instances.json` next to the OBJ (for
///   `scene.obj`: `scene.obj.instances.json`) when it exists: a JSON object mapping an
///   object/group name to an unsigned 32-bit instance id, e.g.
///   `{"chair_1": 3, "table": 7, "walls": 0}`. Names missing from the sidecar get 0 (void);
///   sidecar names not in the file are ignored. Without a sidecar, distinct names get ids
///   1, 2, 3, ... in order of first appearance.
/// - Colours: vertex colours (`v x y z r g b`) if present, else the material's diffuse `Kd`,
///   else white; OBJ/MTL values are taken as display (sRGB) values in 0..1. A missing or broken
///   MTL file only loses the material colours.
/// - Normals: the file's normals when every vertex has one, else area-weighted normals.
///
/// # Errors
/// [`MeshError::Obj`] when tobj cannot parse the file, [`MeshError::ObjSidecar`] for a malformed
/// sidecar, [`MeshError::FaceIndexOutOfRange`] / [`MeshError::FaceSize`] for bad faces,
/// [`MeshError::Sanity`] if the result is inconsistent (e.g. non-finite positions).
pub fn load_obj(path: &Path) -> Result<CpuMesh, MeshError> {
    load_obj_with(path, false)
}

/// Loads a textured OBJ such as 3RScan's `mesh.refined.v2.obj` (docs/3rscan.md section 3): as
/// [`load_obj`], but every vertex of an object whose material has a diffuse texture (`map_Kd`,
/// relative to the OBJ's folder) takes the texel under its texture coordinate (nearest texel,
/// `v` up, coordinates wrapped into `[0, 1)`). Colours are per vertex, so texture detail finer
/// than the mesh is lost (3RScan's meshes are dense; docs/3rscan.md section 4 says what this
/// changes in the rendered colour image).
///
/// # Errors
/// As [`load_obj`], and [`MeshError::ObjMaterial`] for a missing or malformed `mtllib`,
/// [`MeshError::Texture`] for a missing or undecodable texture, [`MeshError::TexCoords`] for
/// a textured object without `vt`.
pub fn load_textured_obj(path: &Path) -> Result<CpuMesh, MeshError> {
    load_obj_with(path, true)
}

/// The `mtllib` an OBJ names (for error messages), empty if none.
fn mtllib_name(path: &Path) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| {
            text.lines().find_map(|line| {
                line.trim()
                    .strip_prefix("mtllib")
                    .map(|rest| rest.trim().to_owned())
            })
        })
        .unwrap_or_default()
}

/// A decoded texture, RGB8, row 0 at the top.
struct Texture {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Texture {
    fn load(texture: &Path, material: &str, obj: &Path) -> Result<Self, MeshError> {
        let error = |message: String| MeshError::Texture {
            texture: texture.to_path_buf(),
            material: material.to_owned(),
            message,
            path: obj.to_path_buf(),
        };
        let image = image::ImageReader::open(texture)
            .map_err(|e| error(e.to_string()))?
            .with_guessed_format()
            .map_err(|e| error(e.to_string()))?
            .decode()
            .map_err(|e| error(e.to_string()))?
            .into_rgb8();
        if image.width() == 0 || image.height() == 0 {
            return Err(error("the image is empty".to_owned()));
        }
        Ok(Self {
            width: image.width(),
            height: image.height(),
            rgb: image.into_raw(),
        })
    }

    /// The texel under `(u, v)`: `v = 0` is the bottom row, coordinates wrap.
    fn sample(&self, u: f32, v: f32) -> [u8; 3] {
        let wrap = |t: f32| {
            if t.is_finite() {
                t.rem_euclid(1.0)
            } else {
                0.0
            }
        };
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "wrapped into [0, 1) and clamped to the image"
        )]
        let (x, y) = (
            ((wrap(u) * self.width as f32) as u32).min(self.width - 1),
            (((1.0 - wrap(v)) * self.height as f32) as u32).min(self.height - 1),
        );
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

fn load_obj_with(path: &Path, textured: bool) -> Result<CpuMesh, MeshError> {
    let path_buf = || path.to_path_buf();
    let sidecar = read_sidecar(path)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        action: "read",
        source,
        path: path_buf(),
    })?;
    check_face_indices(&bytes, path)?;
    // As `tobj::load_obj` does: the material library is relative to the OBJ's folder.
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let (models, materials) = tobj::load_obj_buf(&mut &bytes[..], &options, |mtl| {
        tobj::load_mtl(folder.join(mtl))
    })
    .map_err(|source| MeshError::Obj {
        source,
        path: path_buf(),
    })?;
    let materials = match materials {
        Ok(materials) => materials,
        Err(error) if textured => {
            return Err(MeshError::ObjMaterial {
                mtl: mtllib_name(path),
                message: error.to_string(),
                path: path_buf(),
            });
        }
        Err(_) => Vec::new(),
    };
    let mut textures: BTreeMap<PathBuf, Texture> = BTreeMap::new();

    let mut ids_by_name: Vec<(String, u32)> = Vec::new();
    let mut mesh = CpuMesh::default();
    for model in &models {
        let instance_id = match &sidecar {
            Some(map) => map.get(&model.name).copied().unwrap_or(0),
            None => {
                if let Some((_, id)) = ids_by_name.iter().find(|(n, _)| *n == model.name) {
                    *id
                } else {
                    let id = u32::try_from(ids_by_name.len() + 1).unwrap_or(u32::MAX);
                    ids_by_name.push((model.name.clone(), id));
                    id
                }
            }
        };
        let m = &model.mesh;
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let num_vertices = positions.len();
        let face_offset = mesh.num_source_faces as usize;
        let mut triangles = Vec::with_capacity(m.indices.len() / 3);
        let mut sources = Vec::with_capacity(m.indices.len() / 3);
        let mut start = 0_usize;
        let mut num_faces = 0_usize;
        let arities: Box<dyn Iterator<Item = usize>> = if m.face_arities.is_empty() {
            Box::new(std::iter::repeat_n(3, m.indices.len() / 3))
        } else {
            Box::new(m.face_arities.iter().map(|&a| a as usize))
        };
        for arity in arities {
            let face = face_offset + num_faces;
            let Some(corners) = m.indices.get(start..start + arity) else {
                return Err(MeshError::FaceSize {
                    face,
                    num_corners: arity,
                    expected: "as many indices as the face arity",
                    path: path_buf(),
                });
            };
            if arity < 3 {
                return Err(MeshError::FaceSize {
                    face,
                    num_corners: arity,
                    expected: "at least 3",
                    path: path_buf(),
                });
            }
            if let Some((corner, &v)) = corners
                .iter()
                .enumerate()
                .find(|&(_, &v)| v as usize >= num_vertices)
            {
                return Err(MeshError::FaceIndexOutOfRange {
                    face,
                    corner,
                    vertex: i64::from(v),
                    num_vertices,
                    path: path_buf(),
                });
            }
            let source = u32::try_from(num_faces).unwrap_or(u32::MAX);
            for pair in corners[1..].windows(2) {
                triangles.push([corners[0], pair[0], pair[1]]);
                sources.push(source);
            }
            start += arity;
            num_faces += 1;
        }
        let normals = if m.normals.len() == m.positions.len() {
            m.normals
                .chunks_exact(3)
                .map(|n| {
                    Vec3::new(n[0], n[1], n[2])
                        .try_normalize()
                        .unwrap_or(Vec3::Z)
                })
                .collect()
        } else {
            vertex_normals(&positions, &triangles)
        };
        let material = m.material_id.and_then(|i| materials.get(i));
        let texture_file = material
            .and_then(|mat| mat.diffuse_texture.as_deref())
            .filter(|_| textured)
            .map(|name| path.parent().unwrap_or(Path::new("")).join(name));
        let colors = if let (Some(texture_file), Some(material)) = (texture_file, material) {
            if m.texcoords.len() != 2 * num_vertices {
                return Err(MeshError::TexCoords {
                    object: model.name.clone(),
                    texture: texture_file,
                    path: path_buf(),
                });
            }
            if !textures.contains_key(&texture_file) {
                let texture = Texture::load(&texture_file, &material.name, path)?;
                textures.insert(texture_file.clone(), texture);
            }
            let texture = &textures[&texture_file];
            m.texcoords
                .chunks_exact(2)
                .map(|uv| texture.sample(uv[0], uv[1]))
                .collect()
        } else if m.vertex_color.len() == m.positions.len() {
            m.vertex_color
                .chunks_exact(3)
                .map(|c| [unit_to_u8(c[0]), unit_to_u8(c[1]), unit_to_u8(c[2])])
                .collect()
        } else {
            let kd = m
                .material_id
                .and_then(|i| materials.get(i))
                .and_then(|mat| mat.diffuse)
                .unwrap_or([1.0; 3]);
            vec![kd.map(unit_to_u8); num_vertices]
        };
        let part = CpuMesh {
            positions,
            normals,
            colors,
            triangle_instance_ids: vec![instance_id; triangles.len()],
            triangle_source_faces: sources,
            triangles,
            num_source_faces: u32::try_from(num_faces).unwrap_or(u32::MAX),
        };
        mesh.append(&part).map_err(|source| MeshError::Sanity {
            source,
            path: path_buf(),
        })?;
    }
    mesh.sanity_check().map_err(|source| MeshError::Sanity {
        source,
        path: path_buf(),
    })?;
    Ok(mesh)
}

/// The element kinds a face corner `v/vt/vn` indexes, in that order.
const CORNER_KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];

/// Checks every index of the `f` and `l` lines before tobj sees them: tobj turns an index
/// reaching before the first element (`-201` with 3 vertices) or far past the last into a
/// `usize` that it multiplies without overflow checks (a panic with debug assertions, a wrong
/// texture coordinate or normal without), found by the `obj` fuzz target (`fuzz/README.md`).
/// A positive index must be at most the file's count of that element, a negative one at most
/// the count read so far (OBJ's relative indices), and 0 is never valid. Lines are split as
/// tobj splits them (whitespace, then `/`); a line tobj cannot read at all is left to tobj.
fn check_face_indices(bytes: &[u8], path: &Path) -> Result<(), MeshError> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Ok(());
    };
    let kind_of = |word: Option<&str>| match word {
        Some("v") => Some(0),
        Some("vt") => Some(1),
        Some("vn") => Some(2),
        _ => None,
    };
    let mut totals = [0_usize; 3];
    for line in text.lines() {
        if let Some(kind) = kind_of(line.split_whitespace().next()) {
            totals[kind] += 1;
        }
    }
    let mut so_far = [0_usize; 3];
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let first = words.next();
        if let Some(kind) = kind_of(first) {
            so_far[kind] += 1;
            continue;
        }
        if !matches!(first, Some("f" | "l")) {
            continue;
        }
        for corner in words {
            for (kind, piece) in corner.split('/').enumerate().take(3) {
                let Ok(index) = piece.parse::<i64>() else {
                    continue; // empty (`v//vn`) or unreadable: tobj's own error
                };
                let available = if index < 0 {
                    so_far[kind]
                } else {
                    totals[kind]
                };
                if index == 0 || index.unsigned_abs() > available as u64 {
                    return Err(MeshError::ObjIndex {
                        line: number + 1,
                        kind: CORNER_KINDS[kind],
                        index,
                        available,
                        path: path.to_path_buf(),
                    });
                }
            }
        }
    }
    Ok(())
}
