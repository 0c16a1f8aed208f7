//! Relationships derived from the placed geometry, with the inverses the published annotator
//! added (`near` both ways, `above` adds `under`).

use std::collections::BTreeSet;

use glam::DVec3;

use super::layout::{Layout, SynthObject};

/// One relationship triplet between two instance ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct SynthRelationship {
    /// Subject instance id.
    pub subject: u16,
    /// Object instance id.
    pub object: u16,
    /// Predicate, one of the mapping's `VisualGenome_rel`.
    pub predicate: &'static str,
}

/// Largest gap between a resting object's bottom and its support's top, metres.
pub const CONTACT_TOLERANCE_M: f64 = 0.01;
/// Two floor-standing objects are `near` when their bounding boxes are closer than this, metres.
pub const NEAR_FURNITURE_M: f64 = 0.6;
/// Two objects of the same class are `near` when their bounding boxes are closer than this.
pub const NEAR_SAME_CLASS_M: f64 = 0.3;
/// `above` needs at least this much free space between the two objects, metres.
pub const ABOVE_CLEARANCE_M: f64 = 0.05;
/// A chair is `with` a table when it faces it and their boxes are closer than this, metres.
pub const WITH_GAP_M: f64 = 0.3;

/// Classes that hold things inside them: a thing whose base lies inside such an object's box is
/// `in` it (books in a shelf, a plant in its pot) rather than `on` it.
const CONTAINERS: [&str; 3] = ["shelf", "pot", "vase"];

fn is_floor_standing(object: &SynthObject) -> bool {
    object.world_bounds().min.z.abs() <= CONTACT_TOLERANCE_M
}

/// Whether `a` rests on the top of one of `b`'s parts, with its centre over that part.
fn rests_on(a: &SynthObject, b: &SynthObject) -> bool {
    let bottom = a.world_bounds().min.z;
    let centre = a.oriented_box().center;
    b.parts.iter().any(|part| {
        let part_box = b.part_box(part);
        let top = part_box.center.z + part_box.sizes.z * 0.5;
        (bottom - top).abs() <= CONTACT_TOLERANCE_M
            && part_box.contains(DVec3::new(centre.x, centre.y, part_box.center.z), 0.0)
    })
}

/// Whether the centre of `a`'s base lies inside `b`'s oriented box, above `b`'s bottom.
fn base_inside(a: &SynthObject, b: &SynthObject) -> bool {
    let a_bounds = a.world_bounds();
    let centre = a.oriented_box().center;
    let base = DVec3::new(centre.x, centre.y, a_bounds.min.z);
    base.z > b.world_bounds().min.z && b.oriented_box().contains(base, 0.0)
}

/// Whether `a` is entirely higher than `b` with its centre over `b`'s outline.
fn hangs_above(a: &SynthObject, b: &SynthObject) -> bool {
    let a_bounds = a.world_bounds();
    let b_box = b.oriented_box();
    let centre = a.oriented_box().center;
    a_bounds.min.z > b.world_bounds().max.z + ABOVE_CLEARANCE_M
        && b_box.contains(DVec3::new(centre.x, centre.y, b_box.center.z), 0.0)
}

/// Whether chair `a` faces table `b` from close by.
fn seated_at(a: &SynthObject, b: &SynthObject) -> bool {
    // A chair's front is its local -y.
    let forward = a.rotation() * DVec3::NEG_Y;
    let to_table = b.oriented_box().center - a.oriented_box().center;
    let flat = DVec3::new(to_table.x, to_table.y, 0.0);
    let Some(direction) = flat.try_normalize() else {
        return false;
    };
    forward.dot(direction) > 0.8 && a.world_bounds().gap(&b.world_bounds()) < WITH_GAP_M
}

/// Collects triplets in insertion order, refusing duplicates like the published annotator.
struct Collector {
    seen: BTreeSet<(u16, u16, &'static str)>,
    list: Vec<SynthRelationship>,
}

impl Collector {
    fn add(&mut self, subject: u16, object: u16, predicate: &'static str) {
        if self.seen.insert((subject, object, predicate)) {
            self.list.push(SynthRelationship {
                subject,
                object,
                predicate,
            });
        }
    }

    /// Adds a triplet and the inverse the annotator derived from it
    /// (`schema::relationships::INVERSE_RULES`).
    fn add_with_inverse(&mut self, subject: u16, object: u16, predicate: &'static str) {
        for (s, p, o) in schema::relationships::with_inverses(subject, predicate, object) {
            self.add(s, o, p);
        }
    }

    fn related(&self, a: u16, b: u16) -> bool {
        self.list
            .iter()
            .any(|r| (r.subject == a && r.object == b) || (r.subject == b && r.object == a))
    }
}

/// Derives the relationships between objects whose class maps to a Visual Genome class
/// (`annotatable(class_name)`), from their placed geometry:
/// - `in`: the subject's base is inside a container's box (shelf, pot, vase);
/// - `on`: the subject's bottom is within 1 cm of the top of one of the object's parts and its
///   centre is over that part;
/// - `with`: a table with each chair facing it from less than 0.3 m;
/// - `above` (+ `under`): the subject is entirely higher (by 5 cm) and its centre is over a
///   floor-standing object;
/// - `near` (both ways): two floor-standing objects less than 0.6 m apart, or two objects of the
///   same class (books excepted) less than 0.3 m apart, when no other relation links them.
#[must_use]
pub fn derive_relationships(
    layout: &Layout,
    annotatable: impl Fn(&str) -> bool,
) -> Vec<SynthRelationship> {
    let objects: Vec<&SynthObject> = layout
        .objects
        .iter()
        .filter(|object| annotatable(object.class_name))
        .collect();
    let mut out = Collector {
        seen: BTreeSet::new(),
        list: Vec::new(),
    };
    for a in &objects {
        for b in &objects {
            if a.id == b.id {
                continue;
            }
            if CONTAINERS.contains(&b.class_name) && base_inside(a, b) {
                out.add_with_inverse(a.id, b.id, "in");
            } else if rests_on(a, b) {
                out.add_with_inverse(a.id, b.id, "on");
            }
        }
    }
    for a in &objects {
        for b in &objects {
            if a.class_name == "table" && b.class_name == "chair" && seated_at(b, a) {
                out.add_with_inverse(a.id, b.id, "with");
            }
        }
    }
    for a in &objects {
        for b in &objects {
            if a.id != b.id && is_floor_standing(b) && !out.related(a.id, b.id) && hangs_above(a, b)
            {
                out.add_with_inverse(a.id, b.id, "above");
            }
        }
    }
    let blocking = out.list.clone();
    let blocked = |a: u16, b: u16| {
        blocking.iter().any(|r| {
            r.predicate != "with"
                && ((r.subject == a && r.object == b) || (r.subject == b && r.object == a))
        })
    };
    for (i, a) in objects.iter().enumerate() {
        for b in &objects[i + 1..] {
            if blocked(a.id, b.id) {
                continue;
            }
            let gap = a.world_bounds().gap(&b.world_bounds());
            let furniture = is_floor_standing(a) && is_floor_standing(b) && gap < NEAR_FURNITURE_M;
            let same_class =
                a.class_name == b.class_name && a.class_name != "book" && gap < NEAR_SAME_CLASS_M;
            if furniture || same_class {
                out.add_with_inverse(a.id, b.id, "near");
            }
        }
    }
    out.list
}
