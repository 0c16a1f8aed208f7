//! Kim et al.'s node similarity: class, position and colour terms and their weighted sum
//! (docs/fross-variants.md section 3.2; `global_sg_kim.py`, `KimSG.compare_*` and
//! `node_similarity`).

use glam::DVec3;

/// Class term by the size of the intersection of the two top-3 class sets: 0, 1, 2, 3 shared
/// classes score 0, 0.8, 0.9, 1.0 (`compare_class`).
pub const CLASS_SCORES: [f64; 4] = [0.0, 0.8, 0.9, 1.0];
/// Classes compared (`argsort()[:3]`).
pub const TOP_CLASSES: usize = 3;
/// Position term: the per-axis difference is divided by this (`(mean1[0] - mean2[0]) / 5`).
pub const POSITION_SCALE: f64 = 5.0;
/// Position term: a scaled difference strictly inside `(-0.112, 0.112)` scores 1, else
/// `0.112 / |z|` (`compare_position`).
pub const POSITION_WINDOW: f64 = 0.112;
/// Weights of the class, position and colour terms (`node_similarity`: `0.5 * cls_score + 0.4 *
/// pos_score + 0.1 * col_score`).
pub const WEIGHTS: [f64; 3] = [0.5, 0.4, 0.1];

/// How the top-3 classes are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ClassTopMode {
    /// The three largest scores, ties to the lower class index (the published `argsort` of the
    /// negated scores; numpy's unstable sort may order ties differently). With one-hot scores
    /// (ground-truth 2D scene graphs) two zero classes fill each top 3, so different classes
    /// share two of them and score 0.9 (the default).
    #[default]
    Published,
    /// Only classes with a positive score take part (one-hot scores of different classes share
    /// nothing).
    Positive,
}

/// The top-3 class indices of a score vector.
#[must_use]
pub fn top_classes(scores: &[f64], mode: ClassTopMode) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scores.len())
        .filter(|&i| mode == ClassTopMode::Published || scores[i] > 0.0)
        .collect();
    // Descending, ties to the lower index (stable).
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    order.truncate(TOP_CLASSES);
    order
}

/// The class term of two top-3 sets.
#[must_use]
pub fn class_score(top_a: &[usize], top_b: &[usize]) -> f64 {
    let shared = top_a.iter().filter(|c| top_b.contains(c)).count();
    CLASS_SCORES[shared.min(CLASS_SCORES.len() - 1)]
}

/// The position term of two means: per axis `z = (a - b) / 5`, 1 inside the window else
/// `0.112 / |z|`, averaged as `I_x / 3 + I_y / 3 + I_z / 3`.
#[must_use]
pub fn position_score(a: DVec3, b: DVec3) -> f64 {
    let term = |d: f64| {
        let z = d / POSITION_SCALE;
        if -POSITION_WINDOW < z && z < POSITION_WINDOW {
            1.0
        } else {
            POSITION_WINDOW / z.abs()
        }
    };
    let d = a - b;
    term(d.x) / 3.0 + term(d.y) / 3.0 + term(d.z) / 3.0
}

/// The colour term: `1 - |a - b| / (255 sqrt 3)` of the two colours' RGB (`compare_color`).
#[must_use]
pub fn colour_score(a: [u8; 3], b: [u8; 3]) -> f64 {
    let squares: i64 = (0..3)
        .map(|i| (i64::from(a[i]) - i64::from(b[i])).pow(2))
        .sum();
    1.0 - (squares as f64).sqrt() / (255.0 * 3f64.sqrt())
}

/// `0.5 * class + 0.4 * position + 0.1 * colour`, summed left to right.
#[must_use]
pub fn total_score(class: f64, position: f64, colour: f64) -> f64 {
    WEIGHTS[0] * class + WEIGHTS[1] * position + WEIGHTS[2] * colour
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_term_counts_shared_top_three_classes() {
        let a = top_classes(&[0.1, 0.5, 0.2, 0.15, 0.05], ClassTopMode::Published);
        assert_eq!(a, vec![1, 2, 3]);
        let b = top_classes(&[0.3, 0.4, 0.0, 0.2, 0.1], ClassTopMode::Published);
        assert_eq!(b, vec![1, 0, 3]);
        // {1, 2, 3} and {1, 0, 3} share 2 classes: 0.9.
        assert_eq!(class_score(&a, &b), 0.9);
        assert_eq!(class_score(&a, &a), 1.0);
        assert_eq!(class_score(&[0], &[1]), 0.0);
        assert_eq!(class_score(&[0, 5], &[5, 6]), 0.8);
        // One-hot scores: the published top 3 of class 4 is {4, 0, 1}, of class 7 {7, 0, 1}:
        // they share the two zero classes (0.9); restricted to positive scores they share none.
        let mut four = vec![0.0; 10];
        four[4] = 1.0;
        let mut seven = vec![0.0; 10];
        seven[7] = 1.0;
        let p = |v: &[f64]| top_classes(v, ClassTopMode::Published);
        assert_eq!(p(&four), vec![4, 0, 1]);
        assert_eq!(class_score(&p(&four), &p(&seven)), 0.9);
        let q = |v: &[f64]| top_classes(v, ClassTopMode::Positive);
        assert_eq!(class_score(&q(&four), &q(&seven)), 0.0);
        assert_eq!(class_score(&q(&four), &q(&four)), 0.8);
    }

    #[test]
    fn position_term_by_hand() {
        // dx = 0.5 m: z = 0.1, inside; dy = 1 m: z = 0.2, 0.112 / 0.2 = 0.56; dz = -2 m:
        // z = -0.4, 0.112 / 0.4 = 0.28. (1 + 0.56 + 0.28) / 3 = 0.61333.
        let s = position_score(DVec3::new(0.5, 1.0, -2.0), DVec3::ZERO);
        assert!(
            (s - (1.0 / 3.0 + 0.56 / 3.0 + 0.28 / 3.0)).abs() < 1e-15,
            "{s}"
        );
        // z = 0.112 exactly is outside the open window: 0.112 / 0.112 = 1 as well.
        assert_eq!(position_score(DVec3::ZERO, DVec3::ZERO), 1.0);
    }

    #[test]
    fn colour_term_and_weights_by_hand() {
        assert_eq!(colour_score([10, 20, 30], [10, 20, 30]), 1.0);
        // Black vs white: distance 255 sqrt 3, score 0.
        assert!(colour_score([0, 0, 0], [255, 255, 255]).abs() < 1e-15);
        // (0,0,0) vs (255,0,0): 1 - 1/sqrt 3.
        let s = colour_score([0, 0, 0], [255, 0, 0]);
        assert!((s - (1.0 - 1.0 / 3f64.sqrt())).abs() < 1e-15);
        // 0.5 * 0.9 + 0.4 * 1 + 0.1 * 0.5 = 0.9.
        assert!((total_score(0.9, 1.0, 0.5) - 0.9).abs() < 1e-15);
    }
}
