//! The furnished room: every object as a set of boxes and upright cylinders in the Replica world
//! frame (metres, z up, floor surface at z = 0), and Replica's class list. [`super::room`]
//! places the objects from a seeded random generator.

use glam::{DQuat, DVec3};

/// The primitive shape of one part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// An axis-aligned box (in the object frame) with the part's half extents.
    Box,
    /// An upright cylinder (axis = object z) of radius `half_extents.x` and half height
    /// `half_extents.z` (`half_extents.y` equals `half_extents.x`).
    Cylinder,
}

/// One solid part of an object, in the object frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Part {
    /// Box or cylinder.
    pub shape: Shape,
    /// Centre of the part in the object frame, metres.
    pub center_in_object: DVec3,
    /// Half extents along the object axes, metres.
    pub half_extents: DVec3,
}

impl Part {
    pub(super) fn cuboid(center_in_object: DVec3, size: DVec3) -> Self {
        Self {
            shape: Shape::Box,
            center_in_object,
            half_extents: size * 0.5,
        }
    }

    pub(super) fn cylinder(center_in_object: DVec3, radius: f64, height: f64) -> Self {
        Self {
            shape: Shape::Cylinder,
            center_in_object,
            half_extents: DVec3::new(radius, radius, height * 0.5),
        }
    }

    /// A cylinder standing on the object origin (its base at z = 0).
    pub(super) fn standing_cylinder(radius: f64, height: f64) -> Self {
        Self::cylinder(DVec3::new(0.0, 0.0, height / 2.0), radius, height)
    }
}

/// One object instance of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthObject {
    /// Instance id (`object_id` in `mesh_semantic.ply`), 1-based and dense.
    pub id: u16,
    /// Replica class name (a key of the mapping's `Replica2VisualGenome`).
    pub class_name: &'static str,
    /// Replica class id: 1-based position of `class_name` in the Replica class list.
    pub class_id: i32,
    /// Origin of the object frame in the world, metres.
    pub position: DVec3,
    /// Rotation of the object frame about the world z axis, radians.
    pub yaw_rad: f64,
    /// The solid parts, in the object frame.
    pub parts: Vec<Part>,
    /// Base albedo colour, 8-bit RGB.
    pub color: [u8; 3],
}

/// An oriented bounding box in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox {
    /// World centre, metres.
    pub center: DVec3,
    /// Full edge lengths along the box axes, metres.
    pub sizes: DVec3,
    /// Box-to-world rotation (about z only here).
    pub rotation: DQuat,
}

impl OrientedBox {
    /// Whether a world point lies inside the box, grown by `margin` metres on every side.
    #[must_use]
    pub fn contains(&self, point: DVec3, margin: f64) -> bool {
        let local = self.rotation.inverse() * (point - self.center);
        let half = self.sizes * 0.5 + DVec3::splat(margin);
        local.x.abs() <= half.x && local.y.abs() <= half.y && local.z.abs() <= half.z
    }

    /// The eight world corners.
    #[must_use]
    pub fn corners(&self) -> [DVec3; 8] {
        let half = self.sizes * 0.5;
        std::array::from_fn(|k| {
            let sign = DVec3::new(
                if k & 1 == 0 { -1.0 } else { 1.0 },
                if k & 2 == 0 { -1.0 } else { 1.0 },
                if k & 4 == 0 { -1.0 } else { 1.0 },
            );
            self.center + self.rotation * (sign * half)
        })
    }
}

/// An axis-aligned box in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Minimum corner, metres.
    pub min: DVec3,
    /// Maximum corner, metres.
    pub max: DVec3,
}

impl Aabb {
    /// The empty box (grows from nothing).
    pub const EMPTY: Self = Self {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    /// Grows the box to hold `point`.
    pub fn grow(&mut self, point: DVec3) {
        self.min = self.min.min(point);
        self.max = self.max.max(point);
    }

    /// Centre of the box.
    #[must_use]
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// Euclidean distance between the two boxes (0 when they touch or overlap).
    #[must_use]
    pub fn gap(&self, other: &Self) -> f64 {
        let d = (other.min - self.max)
            .max(self.min - other.max)
            .max(DVec3::ZERO);
        d.length()
    }
}

impl SynthObject {
    /// Object-to-world rotation.
    #[must_use]
    pub fn rotation(&self) -> DQuat {
        DQuat::from_rotation_z(self.yaw_rad)
    }

    /// Maps a point of the object frame into the world.
    #[must_use]
    pub fn to_world(&self, point_in_object: DVec3) -> DVec3 {
        self.position + self.rotation() * point_in_object
    }

    /// Bounds of the parts in the object frame.
    #[must_use]
    pub fn local_bounds(&self) -> Aabb {
        let mut bounds = Aabb::EMPTY;
        for part in &self.parts {
            bounds.grow(part.center_in_object - part.half_extents);
            bounds.grow(part.center_in_object + part.half_extents);
        }
        bounds
    }

    /// The oriented bounding box written to `info_semantic.json`: the parts' bounds in the
    /// object frame, rotated by the object's yaw.
    #[must_use]
    pub fn oriented_box(&self) -> OrientedBox {
        let local = self.local_bounds();
        OrientedBox {
            center: self.to_world(local.center()),
            sizes: local.max - local.min,
            rotation: self.rotation(),
        }
    }

    /// World axis-aligned bounds of the parts (cylinders as their boxes).
    #[must_use]
    pub fn world_bounds(&self) -> Aabb {
        let mut bounds = Aabb::EMPTY;
        for part in &self.parts {
            for corner in self.part_box(part).corners() {
                bounds.grow(corner);
            }
        }
        bounds
    }

    /// A part's box in the world frame.
    #[must_use]
    pub fn part_box(&self, part: &Part) -> OrientedBox {
        OrientedBox {
            center: self.to_world(part.center_in_object),
            sizes: part.half_extents * 2.0,
            rotation: self.rotation(),
        }
    }
}

/// The room: interior `[0, length] x [0, width] x [0, height]`, walls outside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Interior extent along x, metres.
    pub length_m: f64,
    /// Interior extent along y, metres.
    pub width_m: f64,
    /// Interior height, metres.
    pub height_m: f64,
    /// Every object, ids 1..=K in order.
    pub objects: Vec<SynthObject>,
}

/// Thickness of floor, ceiling and wall slabs, metres.
pub const SLAB_M: f64 = 0.1;

/// Replica's class list: ids 1..=101 in this order (the keys of the published mapping's
/// `Replica2VisualGenome`, in file order; docs/replica-format.md 3).
pub const REPLICA_CLASSES: [&str; 101] = [
    "backpack",
    "base-cabinet",
    "basket",
    "bathtub",
    "beam",
    "beanbag",
    "bed",
    "bench",
    "bike",
    "bin",
    "blanket",
    "blinds",
    "book",
    "bottle",
    "box",
    "bowl",
    "camera",
    "cabinet",
    "candle",
    "chair",
    "chopping-board",
    "clock",
    "cloth",
    "clothing",
    "coaster",
    "comforter",
    "computer-keyboard",
    "cup",
    "cushion",
    "curtain",
    "ceiling",
    "cooktop",
    "countertop",
    "desk",
    "desk-organizer",
    "desktop-computer",
    "door",
    "exercise-ball",
    "faucet",
    "floor",
    "handbag",
    "hair-dryer",
    "handrail",
    "indoor-plant",
    "knife-block",
    "kitchen-utensil",
    "lamp",
    "laptop",
    "major-appliance",
    "mat",
    "microwave",
    "monitor",
    "mouse",
    "nightstand",
    "pan",
    "panel",
    "paper-towel",
    "phone",
    "picture",
    "pillar",
    "pillow",
    "pipe",
    "plant-stand",
    "plate",
    "pot",
    "rack",
    "refrigerator",
    "remote-control",
    "scarf",
    "sculpture",
    "shelf",
    "shoe",
    "shower-stall",
    "sink",
    "small-appliance",
    "sofa",
    "stair",
    "stool",
    "switch",
    "table",
    "table-runner",
    "tablet",
    "tissue-paper",
    "toilet",
    "toothbrush",
    "towel",
    "tv-screen",
    "tv-stand",
    "umbrella",
    "utensil-holder",
    "vase",
    "vent",
    "wall",
    "wall-cabinet",
    "wall-plug",
    "wardrobe",
    "window",
    "rug",
    "logo",
    "bag",
    "set-of-clothing",
];

/// The Replica class id of a class name (1-based position in [`REPLICA_CLASSES`]).
#[must_use]
pub fn class_id(class_name: &str) -> Option<i32> {
    REPLICA_CLASSES
        .iter()
        .position(|&name| name == class_name)
        .and_then(|index| i32::try_from(index + 1).ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_ids_follow_the_replica_list() {
        // docs/replica-format.md 3: backpack is 1 and book is 13 (habitat's room_0 test).
        assert_eq!(class_id("backpack"), Some(1));
        assert_eq!(class_id("book"), Some(13));
        assert_eq!(class_id("set-of-clothing"), Some(101));
        assert_eq!(class_id("no-such-class"), None);
    }
}
