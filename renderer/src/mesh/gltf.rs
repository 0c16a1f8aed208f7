//! glTF 2.0 (`.gltf` / `.glb`) loading into [`CpuMesh`].

use std::path::Path;

use glam::{DMat3, DMat4, DVec3, Vec3};

use super::cpu_mesh::vertex_normals;
use super::{CpuMesh, MeshError};

/// Linear [0, 1] to 8-bit sRGB.
pub(crate) fn linear_to_srgb_u8(linear: f32) -> u8 {
    let c = f64::from(linear).clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "s is in 0..=1, so the product is in 0..=255"
    )]
    let byte = (s * 255.0).round() as u8;
    byte
}

/// Loads a `.gltf` or `.glb` file.
///
/// - Every triangle primitive (modes `TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN`) of every node
///   of the default scene (else the first scene, else every root node) is loaded, with the node's
///   world transform applied to positions (and its inverse transpose to normals). Point and line
///   primitives are skipped. Mirroring transforms (negative determinant) get their winding
///   flipped so triangles stay counter-clockwise from the front.
/// - Instance id: the node's `extras` `{"instance_id": n}` (an unsigned 32-bit integer), else the
///   nearest ancestor's, else 0.
/// - Colour: `COLOR_0` times the material's base colour factor, else the factor alone (white
///   without material). glTF colours are linear; they are encoded to 8-bit sRGB.
/// - Normals: `NORMAL` when present, else area-weighted normals of the primitive.
/// - Each triangle is its own source face. Images are not loaded.
///
/// # Errors
/// [`MeshError::Gltf`] when the file cannot be parsed or validated or its buffers loaded,
/// [`MeshError::GltfPrimitive`] for primitives without positions, with out-of-range indices or
/// unreadable accessors, [`MeshError::GltfNode`] for a malformed `instance_id` or a node cycle,
/// [`MeshError::Sanity`] if the result is inconsistent (e.g. non-finite positions).
pub fn load_gltf(path: &Path) -> Result<CpuMesh, MeshError> {
    let path_buf = || path.to_path_buf();
    let gltf_error = |source| MeshError::Gltf {
        source,
        path: path_buf(),
    };
    let file = std::fs::File::open(path).map_err(|e| gltf_error(::gltf::Error::Io(e)))?;
    let ::gltf::Gltf { document, blob } =
        ::gltf::Gltf::from_reader_without_validation(std::io::BufReader::new(file))
            .map_err(gltf_error)?;
    // gltf-json's validation indexes `accessors` with a primitive's POSITION index before
    // checking it (a panic on `{"meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]}`
    // without accessors): check those indices first, then validate as `Gltf::open` does.
    let json = document.into_json();
    check_position_accessors(&json).map_err(gltf_error)?;
    let document = ::gltf::Document::from_json(json).map_err(gltf_error)?;
    let buffers = ::gltf::import_buffers(&document, path.parent(), blob).map_err(gltf_error)?;

    let roots: Vec<::gltf::Node<'_>> = if let Some(scene) = document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        scene.nodes().collect()
    } else {
        let mut is_child = vec![false; document.nodes().len()];
        for node in document.nodes() {
            for child in node.children() {
                if let Some(c) = is_child.get_mut(child.index()) {
                    *c = true;
                }
            }
        }
        document
            .nodes()
            .filter(|n| !is_child.get(n.index()).copied().unwrap_or(false))
            .collect()
    };

    let mut mesh = CpuMesh::default();
    let mut visited = vec![false; document.nodes().len()];
    // Depth-first, children in order; the stack holds (node, parent world transform, parent id).
    let mut stack: Vec<(::gltf::Node<'_>, DMat4, u32)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY, 0))
        .collect();
    while let Some((node, parent_from_world, parent_id)) = stack.pop() {
        let index = node.index();
        match visited.get_mut(index) {
            Some(seen) if !*seen => *seen = true,
            _ => {
                return Err(MeshError::GltfNode {
                    node: index,
                    problem: "reached twice (a cycle or a node shared between parents)".to_owned(),
                    path: path_buf(),
                });
            }
        }
        let local = node.transform().matrix().map(|col| col.map(f64::from));
        let world_from_node = parent_from_world * DMat4::from_cols_array_2d(&local);
        let instance_id = node_instance_id(path, &node)?.unwrap_or(parent_id);
        if let Some(node_mesh) = node.mesh() {
            for primitive in node_mesh.primitives() {
                add_primitive(
                    path,
                    &mut mesh,
                    &node,
                    &node_mesh,
                    &primitive,
                    &buffers,
                    world_from_node,
                    instance_id,
                )?;
            }
        }
        let children: Vec<_> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world_from_node, instance_id));
        }
    }
    mesh.sanity_check().map_err(|source| MeshError::Sanity {
        source,
        path: path_buf(),
    })?;
    Ok(mesh)
}

/// A POSITION accessor index past `accessors` is the validation error it is, not the panic
/// gltf-json's validation hook gives for it.
fn check_position_accessors(json: &::gltf::json::Root) -> Result<(), ::gltf::Error> {
    use ::gltf::json::mesh::Semantic;
    use ::gltf::json::validation::{Checked, Error};
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                && index.value() >= json.accessors.len()
            {
                let place = ::gltf::json::Path::new()
                    .field("meshes")
                    .index(m)
                    .field("primitives")
                    .index(p)
                    .field("attributes")
                    .key("POSITION");
                return Err(::gltf::Error::Validation(vec![(
                    place,
                    Error::IndexOutOfBounds,
                )]));
            }
        }
    }
    Ok(())
}

/// The node's own `extras.instance_id`, if any.
fn node_instance_id(path: &Path, node: &::gltf::Node<'_>) -> Result<Option<u32>, MeshError> {
    let Some(raw) = node.extras() else {
        return Ok(None);
    };
    let problem = |problem: String| MeshError::GltfNode {
        node: node.index(),
        problem,
        path: path.to_path_buf(),
    };
    let value: serde_json::Value = serde_json::from_str(raw.get())
        .map_err(|e| problem(format!("extras are not valid JSON: {e}")))?;
    let Some(id) = value.get("instance_id") else {
        return Ok(None);
    };
    id.as_u64()
        .and_then(|v| u32::try_from(v).ok())
        .map(Some)
        .ok_or_else(|| {
            problem(format!(
                "extras.instance_id is {id}, expected an unsigned 32-bit integer"
            ))
        })
}

/// The element types the readers of `add_primitive` take (glTF 2.0 section 3.7.2.1): the gltf
/// crate's readers assert them (a panic with debug assertions, a misread without) instead of
/// returning an error, so they are checked first. Found by the `gltf` fuzz target (a VEC4
/// POSITION accessor).
fn check_accessor_types(primitive: &::gltf::Primitive<'_>) -> Result<(), String> {
    use ::gltf::Semantic;
    use ::gltf::accessor::{DataType, Dimensions};
    let describe =
        |a: &::gltf::Accessor<'_>| format!("{:?} of {:?}", a.dimensions(), a.data_type());
    for (semantic, accessor) in primitive.attributes() {
        let (ok, expected) = match semantic {
            Semantic::Positions | Semantic::Normals => (
                accessor.dimensions() == Dimensions::Vec3 && accessor.data_type() == DataType::F32,
                "Vec3 of F32",
            ),
            Semantic::Colors(0) => (
                matches!(accessor.dimensions(), Dimensions::Vec3 | Dimensions::Vec4)
                    && matches!(
                        accessor.data_type(),
                        DataType::F32 | DataType::U8 | DataType::U16
                    ),
                "Vec3 or Vec4 of F32, U8 or U16",
            ),
            _ => (true, ""),
        };
        if !ok {
            return Err(format!(
                "the {semantic:?} accessor {} is {}, expected {expected}",
                accessor.index(),
                describe(&accessor)
            ));
        }
    }
    if let Some(indices) = primitive.indices()
        && !(indices.dimensions() == Dimensions::Scalar
            && matches!(
                indices.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            ))
    {
        return Err(format!(
            "the indices accessor {} is {}, expected Scalar of U8, U16 or U32",
            indices.index(),
            describe(&indices)
        ));
    }
    // After the types: an extent is only meaningful for an element size the readers take.
    for (_, accessor) in primitive.attributes() {
        check_accessor_extent(&accessor)?;
    }
    if let Some(indices) = primitive.indices() {
        check_accessor_extent(&indices)?;
    }
    Ok(())
}

/// The most elements an accessor without a buffer view may have: the gltf crate allocates such
/// an accessor's elements (zeros, for sparse accessors) before reading them, so its count is
/// bounded (2^27, over a hundred times the vertices of a Replica mesh).
const MAX_VIEWLESS_ACCESSOR_COUNT: usize = 1 << 27;

/// An accessor's elements lie within its buffer view (glTF 2.0 section 3.6.2.4: `count` is at
/// least 1, and `byteOffset + stride * (count - 1) + element size` at most the view's length).
/// The gltf crate's reader computes that end without overflow checks, so a count of 0
/// underflowed (a panic with debug assertions; found by the `gltf` fuzz target,
/// fuzz/README.md) and a huge count could wrap.
fn check_accessor_extent(accessor: &::gltf::Accessor<'_>) -> Result<(), String> {
    let count = accessor.count();
    if count == 0 {
        return Err(format!(
            "accessor {} has count 0, expected at least 1",
            accessor.index()
        ));
    }
    let Some(view) = accessor.view() else {
        if count > MAX_VIEWLESS_ACCESSOR_COUNT {
            return Err(format!(
                "accessor {} without a buffer view has count {count}, at most \
                 {MAX_VIEWLESS_ACCESSOR_COUNT} allowed",
                accessor.index()
            ));
        }
        return Ok(());
    };
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    let end = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(accessor.offset()))
        .and_then(|n| n.checked_add(size));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(format!(
            "accessor {} ({count} elements of {size} bytes, stride {stride}, offset {}) does \
             not fit its buffer view {} of {} bytes",
            accessor.index(),
            accessor.offset(),
            view.index(),
            view.length()
        )),
    }
}

#[expect(clippy::too_many_arguments, reason = "internal helper of one loop")]
fn add_primitive(
    path: &Path,
    mesh: &mut CpuMesh,
    node: &::gltf::Node<'_>,
    node_mesh: &::gltf::Mesh<'_>,
    primitive: &::gltf::Primitive<'_>,
    buffers: &[::gltf::buffer::Data],
    world_from_node: DMat4,
    instance_id: u32,
) -> Result<(), MeshError> {
    use ::gltf::mesh::Mode;
    let problem = |problem: &str| MeshError::GltfPrimitive {
        node: node.index(),
        mesh: node_mesh.index(),
        primitive: primitive.index(),
        problem: problem.to_owned(),
        path: path.to_path_buf(),
    };
    let mode = primitive.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Ok(());
    }
    check_accessor_types(primitive).map_err(|p| problem(&p))?;
    let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let Some(positions) = reader.read_positions() else {
        return Err(problem(
            "no POSITION attribute, or its accessor data is missing or out of range",
        ));
    };
    let positions: Vec<Vec3> = positions
        .map(|p| {
            world_from_node
                .transform_point3(Vec3::from_array(p).as_dvec3())
                .as_vec3()
        })
        .collect();
    let num_vertices = positions.len();
    let element_indices: Vec<u32> = match primitive.indices() {
        Some(_) => match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => return Err(problem("indices accessor data is missing or out of range")),
        },
        None => {
            (0..u32::try_from(num_vertices).map_err(|_| problem("too many vertices"))?).collect()
        }
    };
    if let Some(&bad) = element_indices
        .iter()
        .find(|&&i| i as usize >= num_vertices)
    {
        return Err(problem(&format!(
            "index {bad} is out of range for {num_vertices} vertices"
        )));
    }
    let mut triangles: Vec<[u32; 3]> = match mode {
        Mode::TriangleStrip => element_indices
            .windows(3)
            .enumerate()
            .map(|(k, w)| {
                if k % 2 == 0 {
                    [w[0], w[1], w[2]]
                } else {
                    [w[1], w[0], w[2]]
                }
            })
            .collect(),
        Mode::TriangleFan => element_indices
            .get(1..)
            .unwrap_or_default()
            .windows(2)
            .map(|w| [element_indices[0], w[0], w[1]])
            .collect(),
        _ => {
            if !element_indices.len().is_multiple_of(3) {
                return Err(problem(&format!(
                    "{} indices is not a multiple of 3",
                    element_indices.len()
                )));
            }
            element_indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        }
    };
    let normal_from_node = DMat3::from_mat4(world_from_node);
    if normal_from_node.determinant() < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    let normals = match reader.read_normals() {
        Some(normals) => {
            let inverse_transpose = normal_from_node.inverse().transpose();
            let normals: Vec<Vec3> = normals
                .map(|n| {
                    (inverse_transpose * Vec3::from_array(n).as_dvec3())
                        .try_normalize()
                        .unwrap_or(DVec3::Z)
                        .as_vec3()
                })
                .collect();
            if normals.len() != num_vertices {
                return Err(problem(&format!(
                    "NORMAL has {} entries, POSITION {num_vertices}",
                    normals.len()
                )));
            }
            normals
        }
        None => vertex_normals(&positions, &triangles),
    };
    let factor = primitive
        .material()
        .pbr_metallic_roughness()
        .base_color_factor();
    let to_srgb = |c: [f32; 4]| {
        [
            linear_to_srgb_u8(c[0] * factor[0]),
            linear_to_srgb_u8(c[1] * factor[1]),
            linear_to_srgb_u8(c[2] * factor[2]),
        ]
    };
    let colors: Vec<[u8; 3]> = match reader.read_colors(0) {
        Some(colors) => {
            let colors: Vec<[u8; 3]> = colors.into_rgba_f32().map(to_srgb).collect();
            if colors.len() != num_vertices {
                return Err(problem(&format!(
                    "COLOR_0 has {} entries, POSITION {num_vertices}",
                    colors.len()
                )));
            }
            colors
        }
        None => vec![to_srgb([1.0; 4]); num_vertices],
    };
    let num_triangles =
        u32::try_from(triangles.len()).map_err(|_| problem("too many triangles"))?;
    let part = CpuMesh {
        positions,
        normals,
        colors,
        triangle_instance_ids: vec![instance_id; triangles.len()],
        triangle_source_faces: (0..num_triangles).collect(),
        triangles,
        num_source_faces: num_triangles,
    };
    mesh.append(&part).map_err(|source| MeshError::Sanity {
        source,
        path: path.to_path_buf(),
    })
}
