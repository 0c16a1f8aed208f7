//! Placing the furnished room of [`Layout`]: which objects, which supports which, and every size
//! and position drawn from a seeded random generator.

use glam::{DQuat, DVec3};
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use super::layout::{Layout, Part, SLAB_M, SynthObject, class_id};

/// Collects objects, numbering them 1, 2, ... in insertion order.
struct Builder {
    objects: Vec<SynthObject>,
}

impl Builder {
    fn add(
        &mut self,
        class_name: &'static str,
        position: DVec3,
        yaw_rad: f64,
        color: [u8; 3],
        parts: Vec<Part>,
    ) -> usize {
        let index = self.objects.len();
        let id =
            u16::try_from(index + 1).expect("a synthetic room has far fewer than 65535 objects");
        let class_id =
            class_id(class_name).expect("synth only uses names of the Replica class list");
        self.objects.push(SynthObject {
            id,
            class_name,
            class_id,
            position,
            yaw_rad,
            parts,
            color,
        });
        index
    }
}

fn uniform(rng: &mut ChaCha8Rng, low: f64, high: f64) -> f64 {
    rng.random_range(low..high)
}

/// Jitters a base colour by up to `amount` per channel.
fn tint(rng: &mut ChaCha8Rng, base: [u8; 3], amount: i32) -> [u8; 3] {
    base.map(|channel| {
        let delta = rng.random_range(-amount..=amount);
        u8::try_from((i32::from(channel) + delta).clamp(0, 255)).unwrap_or(channel)
    })
}

/// Places the furnished room. Every size and position is drawn from `rng`, so one seed gives one
/// layout; the structure (which objects, which supports which) is the same for every seed.
#[must_use]
#[expect(
    clippy::too_many_lines,
    reason = "one linear description of the room reads best in one place"
)]
pub fn generate_layout(rng: &mut ChaCha8Rng) -> Layout {
    let length_m = uniform(rng, 5.4, 6.2);
    let width_m = uniform(rng, 3.6, 4.2);
    let height_m = uniform(rng, 2.5, 2.8);
    let (lx, ly, lz) = (length_m, width_m, height_m);
    let mut b = Builder {
        objects: Vec::new(),
    };
    let s = SLAB_M;

    // Shell: floor, ceiling, four walls (slabs outside the interior).
    let floor_color = tint(rng, [150, 110, 75], 12);
    b.add(
        "floor",
        DVec3::ZERO,
        0.0,
        floor_color,
        vec![Part::cuboid(
            DVec3::new(lx / 2.0, ly / 2.0, -s / 2.0),
            DVec3::new(lx + 2.0 * s, ly + 2.0 * s, s),
        )],
    );
    b.add(
        "ceiling",
        DVec3::ZERO,
        0.0,
        tint(rng, [235, 235, 228], 6),
        vec![Part::cuboid(
            DVec3::new(lx / 2.0, ly / 2.0, lz + s / 2.0),
            DVec3::new(lx + 2.0 * s, ly + 2.0 * s, s),
        )],
    );
    let wall_color = tint(rng, [210, 200, 180], 14);
    let walls = [
        (
            DVec3::new(lx / 2.0, -s / 2.0, lz / 2.0),
            DVec3::new(lx + 2.0 * s, s, lz),
        ),
        (
            DVec3::new(lx / 2.0, ly + s / 2.0, lz / 2.0),
            DVec3::new(lx + 2.0 * s, s, lz),
        ),
        (
            DVec3::new(-s / 2.0, ly / 2.0, lz / 2.0),
            DVec3::new(s, ly, lz),
        ),
        (
            DVec3::new(lx + s / 2.0, ly / 2.0, lz / 2.0),
            DVec3::new(s, ly, lz),
        ),
    ];
    for (center, size) in walls {
        b.add(
            "wall",
            DVec3::ZERO,
            0.0,
            wall_color,
            vec![Part::cuboid(center, size)],
        );
    }

    // Window on the front wall (y = 0), door on the right wall (x = length).
    let window_width = uniform(rng, 1.0, 1.4);
    let window_height = uniform(rng, 1.0, 1.2);
    let window_x = uniform(rng, 0.45, 0.6) * lx;
    let window_z = uniform(rng, 0.85, 1.0) + window_height / 2.0;
    b.add(
        "window",
        DVec3::new(window_x, 0.0, window_z),
        0.0,
        tint(rng, [170, 200, 225], 10),
        vec![Part::cuboid(
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(window_width, 0.04, window_height),
        )],
    );
    let door_width = uniform(rng, 0.85, 0.95);
    let door_height = uniform(rng, 2.0, 2.1);
    let door_y = uniform(rng, 0.5, 0.58) * ly;
    b.add(
        "door",
        DVec3::new(lx, door_y, 0.0),
        std::f64::consts::FRAC_PI_2,
        tint(rng, [120, 80, 50], 12),
        vec![
            Part::cuboid(
                DVec3::new(0.0, 0.0, door_height / 2.0),
                DVec3::new(door_width, 0.05, door_height),
            ),
            // The handle, on the room side.
            Part::cuboid(
                DVec3::new(door_width * 0.38, 0.045, 1.0),
                DVec3::new(0.12, 0.04, 0.025),
            ),
        ],
    );

    // Sofa against the left wall (x = 0), facing +x; its cushions on the seat.
    let sofa_length = uniform(rng, 1.8, 2.1);
    let sofa_depth = uniform(rng, 0.85, 0.95);
    let sofa_y = uniform(rng, 0.45, 0.55) * ly;
    let seat_top = uniform(rng, 0.42, 0.46);
    let sofa_yaw = std::f64::consts::FRAC_PI_2;
    // Object frame: x along the sofa, -y towards the room (the front), back at +y.
    let sofa_pos = DVec3::new(sofa_depth / 2.0 + 0.02, sofa_y, 0.0);
    let arm = 0.18;
    let back = 0.2;
    let back_top = uniform(rng, 0.82, 0.9);
    let seat_length = sofa_length - 2.0 * arm;
    let seat_depth = sofa_depth - back;
    b.add(
        "sofa",
        sofa_pos,
        sofa_yaw,
        tint(rng, [70, 95, 140], 15),
        vec![
            Part::cuboid(
                DVec3::new(0.0, -back / 2.0, seat_top / 2.0),
                DVec3::new(seat_length, seat_depth, seat_top),
            ),
            Part::cuboid(
                DVec3::new(0.0, sofa_depth / 2.0 - back / 2.0, back_top / 2.0),
                DVec3::new(sofa_length, back, back_top),
            ),
            Part::cuboid(
                DVec3::new(-(sofa_length - arm) / 2.0, -back / 2.0, 0.3),
                DVec3::new(arm, seat_depth, 0.6),
            ),
            Part::cuboid(
                DVec3::new((sofa_length - arm) / 2.0, -back / 2.0, 0.3),
                DVec3::new(arm, seat_depth, 0.6),
            ),
        ],
    );
    let cushion_size = DVec3::new(uniform(rng, 0.38, 0.44), 0.14, uniform(rng, 0.36, 0.42));
    let cushion_color = tint(rng, [200, 140, 60], 20);
    let cushion_spacing = cushion_size.x + uniform(rng, 0.06, 0.12);
    for side in [-0.5, 0.5] {
        let local = DVec3::new(
            side * cushion_spacing,
            sofa_depth / 2.0 - back - cushion_size.y / 2.0 - 0.01,
            seat_top,
        );
        let rot = DQuat::from_rotation_z(sofa_yaw);
        b.add(
            "cushion",
            sofa_pos + rot * local,
            sofa_yaw,
            cushion_color,
            vec![Part::cuboid(
                DVec3::new(0.0, 0.0, cushion_size.z / 2.0),
                cushion_size,
            )],
        );
    }

    // Table in front of the sofa, slightly turned; chairs around it.
    let table_length = uniform(rng, 1.2, 1.45);
    let table_depth = uniform(rng, 0.78, 0.9);
    let table_height = uniform(rng, 0.73, 0.77);
    let table_yaw = uniform(rng, -0.2, 0.2);
    let sofa_front = sofa_depth + 0.02;
    let half_x_extent =
        (table_length / 2.0) * table_yaw.cos().abs() + (table_depth / 2.0) * table_yaw.sin().abs();
    let table_x = sofa_front + uniform(rng, 0.35, 0.5) + half_x_extent;
    let table_pos = DVec3::new(table_x, uniform(rng, 0.46, 0.54) * ly, 0.0);
    let top_thickness = 0.04;
    let leg = 0.05;
    let mut table_parts = vec![Part::cuboid(
        DVec3::new(0.0, 0.0, table_height - top_thickness / 2.0),
        DVec3::new(table_length, table_depth, top_thickness),
    )];
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        table_parts.push(Part::cuboid(
            DVec3::new(
                sx * (table_length / 2.0 - 0.06),
                sy * (table_depth / 2.0 - 0.06),
                (table_height - top_thickness) / 2.0,
            ),
            DVec3::new(leg, leg, table_height - top_thickness),
        ));
    }
    b.add(
        "table",
        table_pos,
        table_yaw,
        tint(rng, [165, 120, 80], 15),
        table_parts,
    );
    let table_rot = DQuat::from_rotation_z(table_yaw);
    let chair_color = tint(rng, [95, 65, 45], 12);
    let seat_height = uniform(rng, 0.44, 0.47);
    let chair_width = uniform(rng, 0.42, 0.47);
    let chair_gap = uniform(rng, 0.08, 0.16);
    // Two chairs side by side on the +y side, one on the -y side; each faces the table.
    let chair_slots = [
        (
            DVec3::new(
                -(chair_width + chair_gap) / 2.0,
                table_depth / 2.0 + 0.2,
                0.0,
            ),
            0.0,
        ),
        (
            DVec3::new(
                f64::midpoint(chair_width, chair_gap),
                table_depth / 2.0 + 0.2,
                0.0,
            ),
            0.0,
        ),
        (
            DVec3::new(uniform(rng, -0.15, 0.15), -(table_depth / 2.0 + 0.2), 0.0),
            std::f64::consts::PI,
        ),
    ];
    for (offset, turn) in chair_slots {
        let parts = chair_parts(chair_width, seat_height, uniform(rng, 0.86, 0.94));
        b.add(
            "chair",
            table_pos + table_rot * offset,
            table_yaw + turn,
            chair_color,
            parts,
        );
    }

    // Things on the table top (table frame offsets), kept apart from each other.
    let top = table_height;
    // The point of the table top at `x` along its length and `y` across its depth.
    let on_top = |x: f64, y: f64| table_pos + table_rot * DVec3::new(x, y, top);
    let cup_radius = uniform(rng, 0.035, 0.045);
    let cup_height = uniform(rng, 0.085, 0.1);
    let cup_color = tint(rng, [235, 235, 240], 8);
    let cup_x = uniform(rng, -0.45, -0.3) * table_length;
    let cup_spacing = 2.0 * cup_radius + uniform(rng, 0.05, 0.09);
    for dx in [0.0, cup_spacing] {
        let at = on_top(cup_x + dx, uniform(rng, -0.2, -0.1) * table_depth);
        b.add(
            "cup",
            at,
            table_yaw,
            cup_color,
            vec![Part::standing_cylinder(cup_radius, cup_height)],
        );
    }
    let bowl_radius = uniform(rng, 0.08, 0.1);
    let bowl_height = uniform(rng, 0.05, 0.07);
    b.add(
        "bowl",
        on_top(uniform(rng, 0.05, 0.15) * table_length, 0.15 * table_depth),
        table_yaw,
        tint(rng, [190, 60, 50], 15),
        vec![Part::standing_cylinder(bowl_radius, bowl_height)],
    );
    let vase_radius = uniform(rng, 0.05, 0.07);
    let vase_height = uniform(rng, 0.2, 0.28);
    b.add(
        "vase",
        on_top(uniform(rng, 0.3, 0.38) * table_length, -0.12 * table_depth),
        table_yaw,
        tint(rng, [60, 130, 110], 15),
        vec![
            Part::cylinder(
                DVec3::new(0.0, 0.0, vase_height * 0.35),
                vase_radius,
                vase_height * 0.7,
            ),
            Part::cylinder(
                DVec3::new(0.0, 0.0, vase_height * 0.85),
                vase_radius * 0.55,
                vase_height * 0.3,
            ),
        ],
    );

    // Pendant lamp above the table, hanging from the ceiling.
    let shade_radius = uniform(rng, 0.17, 0.22);
    let shade_height = uniform(rng, 0.18, 0.24);
    let shade_bottom = lz - uniform(rng, 0.65, 0.8);
    let cord_length = lz - shade_bottom - shade_height;
    b.add(
        "lamp",
        DVec3::new(table_pos.x, table_pos.y, shade_bottom),
        0.0,
        tint(rng, [240, 220, 150], 10),
        vec![
            Part::standing_cylinder(shade_radius, shade_height),
            Part::cylinder(
                DVec3::new(0.0, 0.0, shade_height + cord_length / 2.0),
                0.012,
                cord_length,
            ),
        ],
    );

    // Bookshelf against the back wall (y = width), open towards -y; books on its second board.
    let shelf_width = uniform(rng, 0.8, 1.0);
    let shelf_depth = uniform(rng, 0.3, 0.36);
    let shelf_height = uniform(rng, 1.6, 1.8);
    let board = 0.025;
    let shelf_pos = DVec3::new(
        lx - uniform(rng, 0.7, 0.9) - shelf_width / 2.0,
        ly - shelf_depth / 2.0 - 0.01,
        0.0,
    );
    let mut shelf_parts = vec![
        Part::cuboid(
            DVec3::new(-(shelf_width - board) / 2.0, 0.0, shelf_height / 2.0),
            DVec3::new(board, shelf_depth, shelf_height),
        ),
        Part::cuboid(
            DVec3::new((shelf_width - board) / 2.0, 0.0, shelf_height / 2.0),
            DVec3::new(board, shelf_depth, shelf_height),
        ),
        Part::cuboid(
            DVec3::new(0.0, (shelf_depth - board) / 2.0, shelf_height / 2.0),
            DVec3::new(shelf_width - 2.0 * board, board, shelf_height),
        ),
    ];
    let num_boards = 4;
    let board_pitch = (shelf_height - board) / f64::from(num_boards);
    let board_tops: Vec<f64> = (0..=num_boards)
        .map(|k| f64::from(k) * board_pitch + board)
        .collect();
    for &board_top in &board_tops {
        shelf_parts.push(Part::cuboid(
            DVec3::new(0.0, -board / 2.0, board_top - board / 2.0),
            DVec3::new(shelf_width - 2.0 * board, shelf_depth - board, board),
        ));
    }
    b.add(
        "shelf",
        shelf_pos,
        0.0,
        tint(rng, [225, 225, 215], 8),
        shelf_parts,
    );
    let books_on = board_tops[1];
    let mut book_x = -shelf_width / 2.0 + board + uniform(rng, 0.05, 0.15);
    for _ in 0..4 {
        let thickness = uniform(rng, 0.03, 0.055);
        let depth = uniform(rng, 0.17, 0.23);
        let tall = uniform(rng, 0.2, 0.29).min(board_pitch - board - 0.02);
        let color = [
            rng.random_range(40..200),
            rng.random_range(40..200),
            rng.random_range(40..200),
        ];
        b.add(
            "book",
            shelf_pos + DVec3::new(book_x + thickness / 2.0, -0.02, books_on),
            0.0,
            color,
            vec![Part::cuboid(
                DVec3::new(0.0, 0.0, tall / 2.0),
                DVec3::new(thickness, depth, tall),
            )],
        );
        book_x += thickness + uniform(rng, 0.004, 0.012);
    }

    // A plant in its pot in the front right corner.
    let pot_radius = uniform(rng, 0.15, 0.19);
    let pot_height = uniform(rng, 0.28, 0.34);
    let pot_pos = DVec3::new(
        lx - pot_radius - uniform(rng, 0.2, 0.3),
        pot_radius + uniform(rng, 0.2, 0.3),
        0.0,
    );
    b.add(
        "pot",
        pot_pos,
        0.0,
        tint(rng, [170, 90, 60], 12),
        vec![Part::standing_cylinder(pot_radius, pot_height)],
    );
    let stem_bottom = pot_height - 0.08;
    let stem_height = uniform(rng, 0.35, 0.45);
    let foliage = uniform(rng, 0.45, 0.6);
    b.add(
        "indoor-plant",
        pot_pos + DVec3::new(0.0, 0.0, stem_bottom),
        uniform(rng, 0.0, 1.5),
        tint(rng, [60, 140, 60], 15),
        vec![
            Part::standing_cylinder(0.025, stem_height),
            Part::cuboid(
                DVec3::new(0.0, 0.0, stem_height + foliage / 2.0 - 0.05),
                DVec3::new(foliage, foliage * 0.9, foliage),
            ),
        ],
    );

    // A picture on the back wall, a bin by the door, a vent in the ceiling.
    let picture_size = DVec3::new(uniform(rng, 0.6, 0.9), 0.03, uniform(rng, 0.45, 0.6));
    b.add(
        "picture",
        DVec3::new(
            uniform(rng, 0.3, 0.4) * lx,
            ly - picture_size.y / 2.0,
            uniform(rng, 1.45, 1.6),
        ),
        0.0,
        tint(rng, [180, 60, 120], 40),
        vec![Part::cuboid(DVec3::ZERO, picture_size)],
    );
    let bin_radius = uniform(rng, 0.13, 0.16);
    b.add(
        "bin",
        DVec3::new(
            lx - bin_radius - 0.08,
            door_y - door_width / 2.0 - bin_radius - 0.15,
            0.0,
        ),
        0.0,
        tint(rng, [90, 90, 95], 10),
        vec![Part::cylinder(DVec3::new(0.0, 0.0, 0.18), bin_radius, 0.36)],
    );
    b.add(
        "vent",
        DVec3::new(window_x, 0.6, lz - 0.01),
        0.0,
        tint(rng, [200, 200, 200], 5),
        vec![Part::cuboid(DVec3::ZERO, DVec3::new(0.45, 0.25, 0.02))],
    );

    Layout {
        length_m,
        width_m,
        height_m,
        objects: b.objects,
    }
}

/// A chair in its own frame: seat at the origin's height, facing -y, backrest at +y.
fn chair_parts(width: f64, seat_height: f64, back_top: f64) -> Vec<Part> {
    let seat = 0.05;
    let leg = 0.04;
    let depth = width;
    let mut parts = vec![
        Part::cuboid(
            DVec3::new(0.0, 0.0, seat_height - seat / 2.0),
            DVec3::new(width, depth, seat),
        ),
        Part::cuboid(
            DVec3::new(
                0.0,
                depth / 2.0 - 0.02,
                f64::midpoint(seat_height, back_top),
            ),
            DVec3::new(width, 0.04, back_top - seat_height),
        ),
    ];
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        parts.push(Part::cuboid(
            DVec3::new(
                sx * (width / 2.0 - leg),
                sy * (depth / 2.0 - leg),
                (seat_height - seat) / 2.0,
            ),
            DVec3::new(leg, leg, seat_height - seat),
        ));
    }
    parts
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng as _;

    use super::*;

    #[test]
    fn ids_are_dense_and_boxes_stay_in_the_room() {
        for seed in 0..20 {
            let layout = generate_layout(&mut ChaCha8Rng::seed_from_u64(seed));
            for (index, object) in layout.objects.iter().enumerate() {
                assert_eq!(usize::from(object.id), index + 1);
                let bounds = object.world_bounds();
                let slack = SLAB_M + 1e-9;
                assert!(bounds.min.x >= -slack && bounds.max.x <= layout.length_m + slack);
                assert!(bounds.min.y >= -slack && bounds.max.y <= layout.width_m + slack);
                assert!(bounds.min.z >= -slack && bounds.max.z <= layout.height_m + slack);
            }
        }
    }
}
