//! The one in-memory mesh type every loader produces.

use glam::{DVec3, Vec3};

use super::error::SanityError;

/// A triangle mesh on the CPU, in the file's own coordinates (Replica: metres, z up).
///
/// Every loader (Replica PLY, glTF, OBJ) produces this type and then calls
/// `sanity_check` so that later stages can index without checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CpuMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Per-vertex colours, RGB 8 bit (same length as `positions`).
    pub colors: Vec<[u8; 3]>,
    /// Triangles as vertex indices, counter-clockwise from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Instance id of every triangle (0 = void / unlabelled).
    pub triangle_instance_ids: Vec<u32>,
    /// For every triangle, the index of the face of the source file it came from
    /// (a Replica quad `k` becomes triangles `2k` = (v0, v1, v2) and `2k + 1` = (v0, v2, v3)).
    pub triangle_source_faces: Vec<u32>,
    /// Number of faces (polygons) of the source file.
    pub num_source_faces: u32,
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshBounds {
    /// Smallest coordinate on every axis.
    pub min: Vec3,
    /// Largest coordinate on every axis.
    pub max: Vec3,
}

impl MeshBounds {
    /// The bounds of `points`, `None` if there are none.
    pub fn from_points(points: &[Vec3]) -> Option<Self> {
        Self::enclosing(points.iter().copied())
    }

    /// The bounds of the points `points` yields, `None` if it yields none.
    pub fn enclosing(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut points = points.into_iter();
        let first = points.next()?;
        let (min, max) = points.fold((first, first), |(min, max), p| (min.min(p), max.max(p)));
        Some(Self { min, max })
    }

    /// The smallest box holding both boxes.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Centre of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Edge lengths of the box.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
}

/// Area-weighted vertex normals of a triangle list; vertices on no (non-degenerate) triangle get
/// +Z so that every normal is a unit vector.
pub(crate) fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut sums = vec![DVec3::ZERO; positions.len()];
    for tri in triangles {
        let [Some(a), Some(b), Some(c)] = tri.map(|i| positions.get(i as usize)) else {
            continue;
        };
        // The cross product's length is twice the area: this weights by area.
        let n = (*b - *a).as_dvec3().cross((*c - *a).as_dvec3());
        for &i in tri {
            if let Some(s) = sums.get_mut(i as usize) {
                *s += n;
            }
        }
    }
    sums.into_iter()
        .map(|s| s.try_normalize().map_or(Vec3::Z, |n| n.as_vec3()))
        .collect()
}

impl CpuMesh {
    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Checks that all per-vertex and per-triangle arrays agree in length, every index is in
    /// range, positions and normals are finite and source faces are below `num_source_faces`.
    ///
    /// # Errors
    /// The first problem found, with the index of the offending vertex or triangle.
    pub fn sanity_check(&self) -> Result<(), SanityError> {
        let num_vertices = self.positions.len();
        if num_vertices > u32::MAX as usize {
            return Err(SanityError::TooManyVertices {
                num_vertices,
                max: u32::MAX as usize,
            });
        }
        let per_vertex = [
            ("normals", self.normals.len()),
            ("colors", self.colors.len()),
        ];
        for (array, actual) in per_vertex {
            check_len(array, actual, num_vertices, "vertex")?;
        }
        let num_triangles = self.triangles.len();
        let per_triangle = [
            ("triangle_instance_ids", self.triangle_instance_ids.len()),
            ("triangle_source_faces", self.triangle_source_faces.len()),
        ];
        for (array, actual) in per_triangle {
            check_len(array, actual, num_triangles, "triangle")?;
        }
        check_finite("positions", &self.positions)?;
        check_finite("normals", &self.normals)?;
        check_indices("triangle", &self.triangles, num_vertices)?;
        if let Some((triangle, &source_face)) = self
            .triangle_source_faces
            .iter()
            .enumerate()
            .find(|&(_, &f)| f >= self.num_source_faces)
        {
            return Err(SanityError::SourceFaceOutOfRange {
                triangle,
                source_face,
                num_source_faces: self.num_source_faces,
            });
        }
        Ok(())
    }

    /// Bounding box of all vertex positions, `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<MeshBounds> {
        MeshBounds::from_points(&self.positions)
    }

    /// Centroid (mean of the three corners) of every triangle.
    ///
    /// Assumes a mesh that passed [`Self::sanity_check`]; out-of-range indices yield NaN.
    pub fn triangle_centroids(&self) -> Vec<Vec3> {
        self.triangles
            .iter()
            .map(|tri| {
                let sum = tri.iter().fold(DVec3::ZERO, |acc, &i| {
                    acc + self
                        .positions
                        .get(i as usize)
                        .map_or(DVec3::NAN, glam::Vec3::as_dvec3)
                });
                (sum / 3.0).as_vec3()
            })
            .collect()
    }

    /// Centroid (mean of the distinct corners) and instance id of every source face, indexed by
    /// source face (`num_source_faces` entries). For a Replica quad this is the mean of its four
    /// vertices.
    ///
    /// Relies on the loaders' fan triangulation: the triangles of a face are consecutive and
    /// share their first corner, so a face's corners are the first triangle's three corners plus
    /// the third corner of each further triangle. Source faces without triangles get the centroid
    /// NaN and instance id 0.
    pub fn source_face_centroids(&self) -> (Vec<Vec3>, Vec<u32>) {
        let num_faces = self.num_source_faces as usize;
        let mut sums = vec![DVec3::ZERO; num_faces];
        let mut counts = vec![0_u32; num_faces];
        let mut ids = vec![0_u32; num_faces];
        let mut previous_face = None;
        for ((tri, &face), &id) in self
            .triangles
            .iter()
            .zip(&self.triangle_source_faces)
            .zip(&self.triangle_instance_ids)
        {
            let (Some(sum), Some(count), Some(face_id)) = (
                sums.get_mut(face as usize),
                counts.get_mut(face as usize),
                ids.get_mut(face as usize),
            ) else {
                continue;
            };
            let corners: &[u32] = if previous_face == Some(face) {
                &tri[2..]
            } else {
                &tri[..]
            };
            for &i in corners {
                *sum += self
                    .positions
                    .get(i as usize)
                    .map_or(DVec3::NAN, glam::Vec3::as_dvec3);
                *count += 1;
            }
            *face_id = id;
            previous_face = Some(face);
        }
        let centroids = sums
            .iter()
            .zip(&counts)
            .map(|(&s, &c)| {
                if c == 0 {
                    Vec3::NAN
                } else {
                    (s / f64::from(c)).as_vec3()
                }
            })
            .collect();
        (centroids, ids)
    }

    /// The distinct triangle instance ids, ascending (0 included if present).
    pub fn instance_ids(&self) -> Vec<u32> {
        let mut ids = self.triangle_instance_ids.clone();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// Replaces `normals` with area-weighted vertex normals computed from the triangles.
    pub fn compute_vertex_normals(&mut self) {
        self.normals = vertex_normals(&self.positions, &self.triangles);
    }

    /// Appends `other`, offsetting its vertex indices and source faces.
    ///
    /// # Errors
    /// If the combined vertex or source face count does not fit in `u32`.
    pub fn append(&mut self, other: &CpuMesh) -> Result<(), SanityError> {
        let too_many = |n: usize| SanityError::TooManyVertices {
            num_vertices: n,
            max: u32::MAX as usize,
        };
        let total = self.positions.len() + other.positions.len();
        let vertex_offset = u32::try_from(self.positions.len()).map_err(|_| too_many(total))?;
        u32::try_from(total).map_err(|_| too_many(total))?;
        let face_offset = self.num_source_faces;
        self.num_source_faces = face_offset.checked_add(other.num_source_faces).ok_or(
            SanityError::TooManyVertices {
                num_vertices: face_offset as usize + other.num_source_faces as usize,
                max: u32::MAX as usize,
            },
        )?;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.colors.extend_from_slice(&other.colors);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| t.map(|i| i.wrapping_add(vertex_offset))),
        );
        self.triangle_instance_ids
            .extend_from_slice(&other.triangle_instance_ids);
        self.triangle_source_faces.extend(
            other
                .triangle_source_faces
                .iter()
                .map(|&f| f.wrapping_add(face_offset)),
        );
        Ok(())
    }
}

pub(crate) fn check_len(
    array: &'static str,
    actual: usize,
    expected: usize,
    per: &'static str,
) -> Result<(), SanityError> {
    if actual == expected {
        Ok(())
    } else {
        Err(SanityError::LengthMismatch {
            array,
            actual,
            expected,
            per,
        })
    }
}

pub(crate) fn check_finite<P: Copy + Into<[f32; 3]>>(
    array: &'static str,
    values: &[P],
) -> Result<(), SanityError> {
    match values
        .iter()
        .map(|&v| v.into())
        .enumerate()
        .find(|(_, v): &(usize, [f32; 3])| !v.iter().all(|c| c.is_finite()))
    {
        Some((vertex, value)) => Err(SanityError::NonFinite {
            array,
            vertex,
            value,
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_indices<const N: usize>(
    face_kind: &'static str,
    faces: &[[u32; N]],
    num_vertices: usize,
) -> Result<(), SanityError> {
    for (face, corners) in faces.iter().enumerate() {
        if let Some((corner, &vertex)) = corners
            .iter()
            .enumerate()
            .find(|&(_, &v)| v as usize >= num_vertices)
        {
            return Err(SanityError::IndexOutOfRange {
                face_kind,
                face,
                corner,
                vertex,
                num_vertices,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_mesh() -> CpuMesh {
        // One unit quad in the z = 0 plane, split (v0, v1, v2), (v0, v2, v3).
        CpuMesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            normals: vec![Vec3::Z; 4],
            colors: vec![[1, 2, 3]; 4],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_instance_ids: vec![7, 7],
            triangle_source_faces: vec![0, 0],
            num_source_faces: 1,
        }
    }

    #[test]
    fn sanity_check_accepts_consistent_mesh() {
        assert_eq!(quad_mesh().sanity_check(), Ok(()));
    }

    #[test]
    fn sanity_check_reports_each_problem() {
        let mut m = quad_mesh();
        m.colors.pop();
        let e = m.sanity_check().unwrap_err().to_string();
        assert_eq!(e, "colors has 3 entries, expected 4 (one per vertex)");

        let mut m = quad_mesh();
        m.triangles[1][2] = 4;
        let e = m.sanity_check().unwrap_err().to_string();
        assert_eq!(
            e,
            "triangle 1 corner 2 refers to vertex 4, but there are only 4 vertices"
        );

        let mut m = quad_mesh();
        m.positions[2].y = f32::NAN;
        let e = m.sanity_check().unwrap_err().to_string();
        assert!(e.starts_with("positions of vertex 2 is not finite"), "{e}");

        let mut m = quad_mesh();
        m.triangle_source_faces[1] = 1;
        let e = m.sanity_check().unwrap_err().to_string();
        assert_eq!(
            e,
            "triangle 1 comes from source face 1, but num_source_faces is 1"
        );
    }

    #[test]
    fn centroids_bounds_and_normals() {
        let m = quad_mesh();
        let (centroids, ids) = m.source_face_centroids();
        assert_eq!(centroids, vec![Vec3::new(0.5, 0.5, 0.0)]);
        assert_eq!(ids, vec![7]);
        // (0+1+1)/3, (0+0+1)/3 for the first triangle.
        let tc = m.triangle_centroids();
        assert!((tc[0] - Vec3::new(2.0 / 3.0, 1.0 / 3.0, 0.0)).length() < 1e-6);
        let b = m.bounds().unwrap();
        assert_eq!(b.min, Vec3::ZERO);
        assert_eq!(b.max, Vec3::new(1.0, 1.0, 0.0));
        let n = vertex_normals(&m.positions, &m.triangles);
        assert_eq!(n, vec![Vec3::Z; 4]);
        assert_eq!(m.instance_ids(), vec![7]);
    }

    #[test]
    fn append_offsets_indices() {
        let mut a = quad_mesh();
        a.append(&quad_mesh()).unwrap();
        assert_eq!(a.triangles[2], [4, 5, 6]);
        assert_eq!(a.triangle_source_faces, vec![0, 0, 1, 1]);
        assert_eq!(a.num_source_faces, 2);
        assert_eq!(a.sanity_check(), Ok(()));
    }
}
