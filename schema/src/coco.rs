//! `2DSG/{train,val,test}.json` (COCO detection files of the per-frame ground-truth boxes) and
//! `2DSG/rel.json` (their relationships), as the published `boxes2coco.py` writes them: Python's
//! `json.dump` without indent (one line, `", "` and `": "` separators, no trailing newline).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde::ser::SerializeMap as _;
use serde_json::Value;

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};
use crate::splits::Split;

/// One entry of `images`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CocoImage {
    /// Image id, running over all scenes of the split in sorted scene order, from 0.
    pub id: u64,
    /// `<scene>-<frame:06>.jpg`.
    pub file_name: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// One entry of `annotations`: a box from `bb.txt`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CocoAnnotation {
    /// Annotation id, running over the split from 0.
    pub id: u64,
    /// Visual Genome class index + 1.
    pub category_id: u32,
    /// Always 0.
    pub iscrowd: u32,
    /// The image.
    pub image_id: u64,
    /// `w * h`.
    pub area: u64,
    /// `[x1, y1, w, h]` with `w = x2 - x1`, `h = y2 - y1`.
    pub bbox: [u32; 4],
}

/// One entry of `categories`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CocoCategory {
    /// Visual Genome class index + 1.
    pub id: u32,
    /// Visual Genome class name.
    pub name: String,
}

/// A COCO detection file.
#[derive(Clone, Debug, PartialEq, Eq, Default, Serialize)]
pub struct CocoFile {
    /// `images`, in file order.
    pub images: Vec<CocoImage>,
    /// `annotations`, in file order.
    pub annotations: Vec<CocoAnnotation>,
    /// `categories`, in file order.
    pub categories: Vec<CocoCategory>,
}

impl CocoFile {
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
        let images = root
            .field("images")?
            .elements()?
            .iter()
            .map(|image| {
                Ok(CocoImage {
                    id: u64_of(&image.field("id")?)?,
                    file_name: image.field("file_name")?.str()?.to_owned(),
                    width: image.field("width")?.u32()?,
                    height: image.field("height")?.u32()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let annotations = root
            .field("annotations")?
            .elements()?
            .iter()
            .map(|annotation| {
                let [x, y, w, h] = annotation.field("bbox")?.elements_exact::<4>()?;
                Ok(CocoAnnotation {
                    id: u64_of(&annotation.field("id")?)?,
                    category_id: annotation.field("category_id")?.u32()?,
                    iscrowd: annotation.field("iscrowd")?.u32()?,
                    image_id: u64_of(&annotation.field("image_id")?)?,
                    area: u64_of(&annotation.field("area")?)?,
                    bbox: [x.u32()?, y.u32()?, w.u32()?, h.u32()?],
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let categories = root
            .field("categories")?
            .elements()?
            .iter()
            .map(|category| {
                Ok(CocoCategory {
                    id: category.field("id")?.u32()?,
                    name: category.field("name")?.str()?.to_owned(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            images,
            annotations,
            categories,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The categories of a mapping: `{"id": i + 1, "name": VisualGenome_list[i]}`.
    #[must_use]
    pub fn categories_of(vg_classes: &[String]) -> Vec<CocoCategory> {
        vg_classes
            .iter()
            .zip(1_u32..)
            .map(|(name, id)| CocoCategory {
                id,
                name: name.clone(),
            })
            .collect()
    }

    /// The file's text as `boxes2coco.py` writes it (one line, no trailing newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        io::to_python_json(self, JsonStyle::Compact)
    }

    /// Streams the file atomically (not synced to disk: the 2D scene graphs can be exported
    /// again), byte-identical to `boxes2coco.py`.
    ///
    /// # Errors
    /// [`crate::error::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_python_json_fast(path, self, JsonStyle::Compact)
    }
}

/// One relationship of a frame: indices into that image's annotations (in file order) and the
/// predicate index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FrameRelationship {
    /// Index of the subject among the image's annotations.
    pub subject: usize,
    /// Index of the object among the image's annotations.
    pub object: usize,
    /// Index into `VisualGenome_rel`.
    pub predicate_index: usize,
}

/// The relationships of every image of one split: image id to its relationships (every image of
/// the split has a key, possibly with no relationships).
pub type SplitRelationships = BTreeMap<u64, Vec<FrameRelationship>>;

/// `2DSG/rel.json`.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct RelFile {
    /// `train`.
    pub train: SplitRelationships,
    /// `val`.
    pub val: SplitRelationships,
    /// `test`.
    pub test: SplitRelationships,
    /// `rel_categories`: `VisualGenome_rel`.
    pub rel_categories: Vec<String>,
}

impl RelFile {
    /// File name inside `2DSG/`.
    pub const FILE_NAME: &'static str = "rel.json";

    /// The relationships of a split.
    #[must_use]
    pub fn split(&self, split: Split) -> &SplitRelationships {
        match split {
            Split::Train => &self.train,
            Split::Validation => &self.val,
            Split::Test => &self.test,
        }
    }

    /// The relationships of a split, mutably.
    pub fn split_mut(&mut self, split: Split) -> &mut SplitRelationships {
        match split {
            Split::Train => &mut self.train,
            Split::Validation => &mut self.val,
            Split::Test => &mut self.test,
        }
    }

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path (an image key that is not a
    /// decimal id is a shape error).
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// Shape errors naming the file and the JSON path.
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let root = JsonNode::root(value, path);
        let split = |name: &str| -> Result<SplitRelationships> {
            let mut out = BTreeMap::new();
            for (key, node) in root.field(name)?.entries()? {
                let image_id: u64 = key
                    .parse()
                    .map_err(|_| node.error(format!("a decimal image id as key (key {key:?})")))?;
                let relationships = node
                    .elements()?
                    .iter()
                    .map(|triplet| {
                        let [subject, object, predicate] = triplet.elements_exact::<3>()?;
                        Ok(FrameRelationship {
                            subject: subject.usize()?,
                            object: object.usize()?,
                            predicate_index: predicate.usize()?,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?;
                out.insert(image_id, relationships);
            }
            Ok(out)
        };
        let rel_categories = root
            .field("rel_categories")?
            .elements()?
            .iter()
            .map(|name| name.str().map(str::to_owned))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            train: split("train")?,
            val: split("val")?,
            test: split("test")?,
            rel_categories,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The file's text as `boxes2coco.py` writes it (one line, no trailing newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        io::to_python_json(self, JsonStyle::Compact)
    }

    /// Streams the file atomically (not synced to disk: the 2D scene graphs can be exported
    /// again), byte-identical to `boxes2coco.py`.
    ///
    /// # Errors
    /// [`crate::error::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_python_json_fast(path, self, JsonStyle::Compact)
    }
}

/// One split of `rel.json`: image id (as a string key, ascending) to `[s, o, predicate]`.
struct SplitJson<'a>(&'a SplitRelationships);

impl Serialize for SplitJson<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (image_id, triplets) in self.0 {
            map.serialize_entry(&image_id, &TripletsJson(triplets))?;
        }
        map.end()
    }
}

/// The triplets of one image as `[[s, o, predicate], ...]`.
struct TripletsJson<'a>(&'a [FrameRelationship]);

impl Serialize for TripletsJson<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.collect_seq(
            self.0
                .iter()
                .map(|t| [t.subject, t.object, t.predicate_index]),
        )
    }
}

impl Serialize for RelFile {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(4))?;
        map.serialize_entry("train", &SplitJson(&self.train))?;
        map.serialize_entry("val", &SplitJson(&self.val))?;
        map.serialize_entry("test", &SplitJson(&self.test))?;
        map.serialize_entry("rel_categories", &self.rel_categories)?;
        map.end()
    }
}

fn u64_of(node: &JsonNode<'_>) -> Result<u64> {
    node.value()
        .as_u64()
        .ok_or_else(|| node.error("a non-negative integer"))
}
