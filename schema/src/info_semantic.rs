//! Replica's `habitat/info_semantic.json`: classes, object instances with oriented boxes, and the
//! instance-to-class table `id_to_label` (see docs/replica-format.md section 3).

use std::path::Path;

use glam::{DMat3, DQuat, DVec3};
use serde_json::{Map, Value};

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};

/// One entry of `classes`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SemanticClass {
    /// Class id (the value `id_to_label` holds).
    pub id: i32,
    /// Class name, e.g. `book`.
    pub name: String,
}

/// `oriented_bbox` of an object, as stored (Replica z-up frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBbox {
    /// `abb.center`: box centre in the box frame.
    pub abb_center: DVec3,
    /// `abb.sizes`: full edge lengths.
    pub abb_sizes: DVec3,
    /// `orientation.rotation`: stored `[x, y, z, w]` in the file.
    pub rotation: DQuat,
    /// `orientation.translation`.
    pub translation: DVec3,
}

/// A box in the Replica world frame (z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldBox {
    /// Box centre in the world.
    pub center: DVec3,
    /// Half edge lengths along the box axes.
    pub half_extents: DVec3,
    /// World-from-box rotation: column `i` is box axis `i` in the world.
    pub world_from_box: DMat3,
}

impl OrientedBbox {
    /// The box in the Replica world frame as habitat interprets it: box-to-world is
    /// `R * (p + translation)`, so the centre is `R * (center + translation)`, the half-extents
    /// are `sizes / 2` and the orientation is `R`. The quaternion is normalised first; a zero
    /// quaternion is the identity rotation, as in habitat-sim v0.2.2 (`ReplicaSemanticScene.cpp`
    /// builds the box transform from Eigen's `normalized()`, which leaves a zero quaternion
    /// unchanged, and Eigen's rotation matrix of the zero quaternion is the identity; see
    /// docs/replica-format.md section 3.1). `None` only when a component is not finite.
    #[must_use]
    pub fn world_box(&self) -> Option<WorldBox> {
        let length = self.rotation.length();
        if !length.is_finite() {
            return None;
        }
        let rotation = if length > 0.0 {
            self.rotation / length
        } else {
            DQuat::IDENTITY
        };
        let world_from_box = DMat3::from_quat(rotation);
        Some(WorldBox {
            center: world_from_box * (self.abb_center + self.translation),
            half_extents: self.abb_sizes.abs() * 0.5,
            world_from_box,
        })
    }
}

impl WorldBox {
    /// A box aligned with the world axes spanning `min` to `max`.
    #[must_use]
    pub fn axis_aligned(min: DVec3, max: DVec3) -> Self {
        Self {
            center: (min + max) * 0.5,
            half_extents: (max - min).abs() * 0.5,
            world_from_box: DMat3::IDENTITY,
        }
    }

    /// The 8 corners in the world; corner `i` takes the maximum along box axis `k` when bit `k`
    /// of `i` is set.
    #[must_use]
    pub fn corners(&self) -> [DVec3; 8] {
        std::array::from_fn(|i| {
            let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            let s = DVec3::new(sign(1), sign(2), sign(4));
            self.center + self.world_from_box * (s * self.half_extents)
        })
    }

    /// World-axis-aligned bounds `(min, max)` of the corners.
    #[must_use]
    pub fn aabb(&self) -> (DVec3, DVec3) {
        let corners = self.corners();
        corners[1..]
            .iter()
            .fold((corners[0], corners[0]), |(min, max), c| {
                (min.min(*c), max.max(*c))
            })
    }

    /// Volume in cubic metres.
    #[must_use]
    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }
}

/// One entry of `objects`.
#[derive(Clone, Debug, PartialEq)]
pub struct SemanticObject {
    /// Instance id.
    pub id: u32,
    /// Class id.
    pub class_id: i32,
    /// Class name.
    pub class_name: String,
    /// The oriented box.
    pub oriented_bbox: OrientedBbox,
}

/// The parts of `info_semantic.json` this toolkit reads (other keys are ignored).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct InfoSemantic {
    /// `classes`, in file order.
    pub classes: Vec<SemanticClass>,
    /// `objects`, in file order.
    pub objects: Vec<SemanticObject>,
    /// `id_to_label[instance_id]` = class id; values <= 0 mean no class.
    pub id_to_label: Vec<i32>,
}

impl InfoSemantic {
    /// File name inside `data/<scene>/habitat/`.
    pub const FILE_NAME: &'static str = "info_semantic.json";

    /// The object with instance id `id`.
    #[must_use]
    pub fn object(&self, id: u32) -> Option<&SemanticObject> {
        self.objects.iter().find(|object| object.id == id)
    }

    /// The class id of instance `id` from `id_to_label`.
    #[must_use]
    pub fn label_of(&self, id: u32) -> Option<i32> {
        usize::try_from(id)
            .ok()
            .and_then(|index| self.id_to_label.get(index))
            .copied()
    }

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// Shape errors naming the file and the JSON path.
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let root = JsonNode::root(value, path);
        let classes = root
            .field("classes")?
            .elements()?
            .iter()
            .map(|class| {
                Ok(SemanticClass {
                    id: class.field("id")?.i32()?,
                    name: class.field("name")?.str()?.to_owned(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let objects = root
            .field("objects")?
            .elements()?
            .iter()
            .map(|object| {
                let bbox = object.field("oriented_bbox")?;
                let abb = bbox.field("abb")?;
                let orientation = bbox.field("orientation")?;
                let [qx, qy, qz, qw] = orientation.field("rotation")?.f64_array::<4>()?;
                Ok(SemanticObject {
                    id: object.field("id")?.u32()?,
                    class_id: object.field("class_id")?.i32()?,
                    class_name: object.field("class_name")?.str()?.to_owned(),
                    oriented_bbox: OrientedBbox {
                        abb_center: DVec3::from_array(abb.field("center")?.f64_array::<3>()?),
                        abb_sizes: DVec3::from_array(abb.field("sizes")?.f64_array::<3>()?),
                        rotation: DQuat::from_xyzw(qx, qy, qz, qw),
                        translation: DVec3::from_array(
                            orientation.field("translation")?.f64_array::<3>()?,
                        ),
                    },
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let id_to_label = root
            .field("id_to_label")?
            .elements()?
            .iter()
            .map(JsonNode::i32)
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            classes,
            objects,
            id_to_label,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The JSON document (only the keys this type holds).
    #[must_use]
    pub fn to_json(&self) -> Value {
        let classes = self
            .classes
            .iter()
            .map(|class| {
                let mut entry = Map::new();
                entry.insert("id".to_owned(), Value::from(class.id));
                entry.insert("name".to_owned(), Value::String(class.name.clone()));
                Value::Object(entry)
            })
            .collect();
        let objects = self
            .objects
            .iter()
            .map(|object| {
                let bbox = &object.oriented_bbox;
                let mut abb = Map::new();
                abb.insert("center".to_owned(), vec3(bbox.abb_center));
                abb.insert("sizes".to_owned(), vec3(bbox.abb_sizes));
                let q = bbox.rotation;
                let mut orientation = Map::new();
                orientation.insert(
                    "rotation".to_owned(),
                    Value::Array([q.x, q.y, q.z, q.w].map(io::float_value).to_vec()),
                );
                orientation.insert("translation".to_owned(), vec3(bbox.translation));
                let mut oriented = Map::new();
                oriented.insert("abb".to_owned(), Value::Object(abb));
                oriented.insert("orientation".to_owned(), Value::Object(orientation));
                let mut entry = Map::new();
                entry.insert("id".to_owned(), Value::from(object.id));
                entry.insert("class_id".to_owned(), Value::from(object.class_id));
                entry.insert(
                    "class_name".to_owned(),
                    Value::String(object.class_name.clone()),
                );
                entry.insert("oriented_bbox".to_owned(), Value::Object(oriented));
                Value::Object(entry)
            })
            .collect();
        let mut root = Map::new();
        root.insert("classes".to_owned(), Value::Array(classes));
        root.insert("objects".to_owned(), Value::Array(objects));
        root.insert(
            "id_to_label".to_owned(),
            Value::Array(self.id_to_label.iter().map(|&v| Value::from(v)).collect()),
        );
        Value::Object(root)
    }

    /// Writes the file atomically (indent 4, Python float formatting).
    ///
    /// # Errors
    /// [`crate::error::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_python_json(path, &self.to_json(), JsonStyle::Indent(4), true)
    }
}

fn vec3(v: DVec3) -> Value {
    Value::Array(v.to_array().map(io::float_value).to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"{
      "classes": [ {"id": 13, "name": "book"} ],
      "objects": [
        { "id": 2, "class_id": 13, "class_name": "book",
          "oriented_bbox": {
            "abb": { "center": [0.12, -0.40, 0.05], "sizes": [0.30, 0.22, 0.04] },
            "orientation": { "rotation": [0.0, 0.0, 0.3826834323650898, 0.9238795325112867],
                             "translation": [1.10, 0.75, -0.60] } } }
      ],
      "id_to_label": [0, -1, 13]
    }"#;

    #[test]
    fn world_box_follows_habitat() {
        let info = InfoSemantic::from_json_str(EXAMPLE, Path::new("info_semantic.json")).unwrap();
        let world = info.objects[0].oriented_bbox.world_box().unwrap();
        // R is 45 degrees about z (quaternion [0, 0, sin 22.5, cos 22.5] in x, y, z, w order);
        // center + t = (1.22, 0.35, -0.55); rotated: x = (1.22 - 0.35) / sqrt 2 = 0.615182...,
        // y = (1.22 + 0.35) / sqrt 2 = 1.110158..., z = -0.55 (computed by hand).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((world.center - DVec3::new(0.87 * s, 1.57 * s, -0.55)).length() < 1e-12);
        assert!((world.half_extents - DVec3::new(0.15, 0.11, 0.02)).length() < 1e-12);
        assert_eq!(info.label_of(2), Some(13));
        assert_eq!(info.label_of(3), None);
    }

    #[test]
    fn zero_quaternion_is_the_identity_as_in_habitat() {
        // habitat-sim v0.2.2: Eigen's normalized() keeps the zero quaternion, whose rotation
        // matrix is the identity; so the box is axis-aligned at center + translation.
        let text = EXAMPLE.replace(
            "[0.0, 0.0, 0.3826834323650898, 0.9238795325112867]",
            "[0.0, 0.0, 0.0, 0.0]",
        );
        let info = InfoSemantic::from_json_str(&text, Path::new("info_semantic.json")).unwrap();
        let world = info.objects[0].oriented_bbox.world_box().unwrap();
        assert_eq!(world.world_from_box, DMat3::IDENTITY);
        assert!((world.center - DVec3::new(1.22, 0.35, -0.55)).length() < 1e-12);
        // A non-unit quaternion is normalised: 2 x (the 45 degree one) is the same box.
        let doubled = EXAMPLE.replace(
            "[0.0, 0.0, 0.3826834323650898, 0.9238795325112867]",
            "[0.0, 0.0, 0.7653668647301796, 1.8477590650225735]",
        );
        let info2 = InfoSemantic::from_json_str(&doubled, Path::new("i.json")).unwrap();
        let a = info2.objects[0].oriented_bbox.world_box().unwrap();
        let b = InfoSemantic::from_json_str(EXAMPLE, Path::new("i.json"))
            .unwrap()
            .objects[0]
            .oriented_bbox
            .world_box()
            .unwrap();
        assert!((a.center - b.center).length() < 1e-12);
        let mut bad = info.objects[0].oriented_bbox;
        bad.rotation.x = f64::NAN;
        assert!(bad.world_box().is_none());
    }

    #[test]
    fn box_corners_and_bounds() {
        // 90 degrees about z maps the box x axis to world y: a 2 x 1 x 0.5 box at the origin
        // spans 1 x 2 x 0.5 in the world (computed by hand).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let b = OrientedBbox {
            abb_center: DVec3::new(0.5, 0.0, 0.0),
            abb_sizes: DVec3::new(2.0, 1.0, 0.5),
            rotation: DQuat::from_xyzw(0.0, 0.0, s, s),
            translation: DVec3::new(0.5, 0.0, 0.0),
        }
        .world_box()
        .unwrap();
        assert!((b.center - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
        let (min, max) = b.aabb();
        assert!((max - min - DVec3::new(1.0, 2.0, 0.5)).length() < 1e-12);
        assert!((b.volume() - 1.0).abs() < 1e-12);
        let a = WorldBox::axis_aligned(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(a.aabb(), (DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0)));
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let info = InfoSemantic::from_json_str(EXAMPLE, Path::new("info_semantic.json")).unwrap();
        let path = dir.path().join("info_semantic.json");
        info.write(&path).unwrap();
        assert_eq!(InfoSemantic::read(&path).unwrap(), info);
    }

    #[test]
    fn missing_sizes_names_the_path() {
        let text = EXAMPLE.replace("\"sizes\"", "\"size\"");
        let message = InfoSemantic::from_json_str(&text, Path::new("info_semantic.json"))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("$.objects[0].oriented_bbox.abb.sizes"),
            "{message}"
        );
    }
}
