//! Per-instance 2D boxes of an instance image, as `frame-XXXXXX.bb.txt` holds them
//! (docs/replica-format.md section 6.5): for every id in the image, 0 and single pixels included,
//! ascending, the inclusive extremes of its pixels. The render command writes them and the
//! annotator's 3D view draws them.

use std::collections::HashMap;

use schema::sequence::InstanceBox;

/// Ids up to this bound (or up to the pixel count) use a dense table; larger ids a hash map.
const DENSE_LIMIT: usize = 1 << 16;

/// The boxes of a row-major instance image of `width` columns, in ascending id order.
#[must_use]
pub fn instance_boxes(ids: &[u32], width: u32) -> Vec<InstanceBox> {
    let width = width.max(1) as usize;
    let Some(&max_id) = ids.iter().max() else {
        return Vec::new();
    };
    let max_id = max_id as usize;
    // [x1, y1, x2, y2]; x1 == u32::MAX marks an id not seen.
    let empty = [u32::MAX, u32::MAX, 0, 0];
    let update = |b: &mut [u32; 4], x: u32, y: u32| {
        if b[0] == u32::MAX {
            *b = [x, y, x, y];
        } else {
            b[0] = b[0].min(x);
            b[2] = b[2].max(x);
            b[3] = y; // rows are visited in increasing order
        }
    };
    let to_box = |id: u32, b: &[u32; 4]| InstanceBox::new(id, b[0], b[1], b[2], b[3]);
    if max_id <= DENSE_LIMIT.max(ids.len()) {
        let mut table = vec![empty; max_id + 1];
        for (y, row) in ids.chunks(width).enumerate() {
            for (x, &id) in row.iter().enumerate() {
                update(&mut table[id as usize], x as u32, y as u32);
            }
        }
        table
            .iter()
            .enumerate()
            .filter(|(_, b)| b[0] != u32::MAX)
            .map(|(id, b)| to_box(id as u32, b))
            .collect()
    } else {
        let mut table: HashMap<u32, [u32; 4]> = HashMap::new();
        for (y, row) in ids.chunks(width).enumerate() {
            for (x, &id) in row.iter().enumerate() {
                update(table.entry(id).or_insert(empty), x as u32, y as u32);
            }
        }
        let mut boxes: Vec<InstanceBox> = table.iter().map(|(&id, b)| to_box(id, b)).collect();
        boxes.sort_unstable_by_key(|b| b.id.0);
        boxes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(id: u32, x1: u32, y1: u32, x2: u32, y2: u32) -> InstanceBox {
        InstanceBox::new(id, x1, y1, x2, y2)
    }

    #[test]
    fn every_id_ascending_with_inclusive_extremes() {
        // 4 x 3 image:
        // 0 0 7 7
        // 3 0 7 0
        // 0 0 0 9
        let ids = [0, 0, 7, 7, 3, 0, 7, 0, 0, 0, 0, 9];
        assert_eq!(
            instance_boxes(&ids, 4),
            vec![
                b(0, 0, 0, 3, 2),
                b(3, 0, 1, 0, 1),
                b(7, 2, 0, 3, 1),
                b(9, 3, 2, 3, 2)
            ]
        );
    }

    #[test]
    fn huge_ids_use_the_sparse_path() {
        let ids = [4_000_000_000, 5, 5, 4_000_000_000];
        assert_eq!(
            instance_boxes(&ids, 2),
            vec![b(5, 0, 0, 1, 1), b(4_000_000_000, 0, 0, 1, 1)]
        );
    }
}
