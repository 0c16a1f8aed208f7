//! What a figure shows, as [`Shape`]s: a projected 3D scene graph (ellipses, edges, labels) and
//! a frame's 2D scene graph (boxes, relationship arrows). Pure: no GPU, no files.

use std::collections::HashMap;

use glam::DVec2;
use renderer::overlay::{GraphView, class_color, predicate_color, text_color_on};
use schema::Intrinsics;

use super::draw::{Align, Figure, Shape};

/// Points on an ellipse outline.
const OUTLINE_POINTS: usize = 96;
/// Points on a curved edge.
const CURVE_POINTS: usize = 24;
/// Curvature step between parallel edges (offset of the curve's middle, per unit chord length,
/// is half of it).
const CURVATURE_STEP: f64 = 0.25;

/// Sizes of what is drawn, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Label font size.
    pub font_size: f64,
    /// Ellipse and box line width.
    pub line_width: f64,
}

impl Style {
    /// Sizes for an image of this width (14 px text and 2 px lines at 960 pixels).
    #[must_use]
    pub fn for_width(width: u32) -> Self {
        let scale = (f64::from(width) / 960.0).max(0.4);
        Self {
            font_size: 14.0 * scale,
            line_width: 2.0 * scale,
        }
    }
}

/// A quadratic curve from `from` to `to` bent by `curvature` (0: straight; the middle of the
/// curve lies `curvature / 2` chord lengths to the left of the chord's middle).
#[must_use]
pub fn curve(from: DVec2, to: DVec2, curvature: f64) -> Vec<DVec2> {
    let chord = to - from;
    let control = (from + to) * 0.5 + chord.perp() * curvature;
    (0..=CURVE_POINTS)
        .map(|i| {
            let t = i as f64 / CURVE_POINTS as f64;
            from * ((1.0 - t) * (1.0 - t)) + control * (2.0 * (1.0 - t) * t) + to * (t * t)
        })
        .collect()
}

/// Curvatures of the edges of each ordered pair: the `j`-th edge of a pair whose reverse also
/// has edges bends by `(j + 1) * step` (so the two directions bend apart); otherwise the edges
/// alternate `0, +step, -step, +2 step, ...`.
fn curvatures(pairs: &[(usize, usize)]) -> Vec<f64> {
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    for &pair in pairs {
        *count.entry(pair).or_default() += 1;
    }
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    pairs
        .iter()
        .map(|&(s, o)| {
            let j = seen.entry((s, o)).or_default();
            let index = *j;
            *j += 1;
            if s != o && count.contains_key(&(o, s)) {
                (index + 1) as f64 * CURVATURE_STEP
            } else {
                let k = index.div_ceil(2) as f64;
                if index % 2 == 1 {
                    k * CURVATURE_STEP
                } else {
                    -k * CURVATURE_STEP
                }
            }
        })
        .collect()
}

/// Moves the ends of a curve inwards by `by` pixels (so arrows stop short of the markers).
fn shorten(points: &mut [DVec2], by: f64) {
    let n = points.len();
    if n < 2 || (points[n - 1] - points[0]).length() < 3.0 * by {
        return;
    }
    let start = points[0] + (points[1] - points[0]).normalize_or_zero() * by;
    let end = points[n - 1] + (points[n - 2] - points[n - 1]).normalize_or_zero() * by;
    points[0] = start;
    points[n - 1] = end;
}

fn name(names: &[String], index: u32) -> String {
    names
        .get(index as usize)
        .cloned()
        .unwrap_or_else(|| format!("#{index}"))
}

/// How a relationship is drawn: an arrow in its predicate's colour along a curve, shortened by
/// `gap` at its ends, with the predicate's name (`label_size` points) at the curve's middle.
struct PredicateArrow {
    label_size: f64,
    gap: f64,
}

impl PredicateArrow {
    /// The label and the arrow of `predicate` from `from` to `to`, the curve bent by `bend`.
    fn shapes(
        &self,
        from: DVec2,
        to: DVec2,
        bend: f64,
        predicate: u32,
        predicates: &[String],
        style: &Style,
    ) -> (Shape, Shape) {
        let color = predicate_color(predicate);
        let mut points = curve(from, to, bend);
        let label = Shape::Label {
            anchor: points[CURVE_POINTS / 2],
            align: Align::Center,
            text: name(predicates, predicate),
            background: color,
            color: text_color_on(color),
            size: self.label_size,
        };
        shorten(&mut points, self.gap);
        let arrow = Shape::Arrow {
            points,
            color,
            width: style.line_width * 0.75,
            head: style.line_width * 5.0,
        };
        (label, arrow)
    }
}

/// The shapes of a projected 3D scene graph: each node's ellipse (class colour) and a dot at its
/// projected mean, each edge as an arrow between the means (predicate colour) labelled with its
/// predicate at its middle, and the class labels on top. Nodes whose ellipse misses the image and
/// whose mean is outside it are left out.
#[must_use]
pub fn graph_shapes(
    view: &GraphView,
    intrinsics: &Intrinsics,
    classes: &[String],
    predicates: &[String],
    style: &Style,
) -> Vec<Shape> {
    let mut shapes = Vec::new();
    let visible: Vec<bool> = view
        .nodes
        .iter()
        .map(|n| {
            n.mean.is_some_and(|m| intrinsics.contains(m))
                || n.ellipse.is_some_and(|e| e.meets(intrinsics))
        })
        .collect();
    for (node, _) in view.nodes.iter().zip(&visible).filter(|(_, v)| **v) {
        if let Some(ellipse) = node.ellipse {
            shapes.push(Shape::Polyline {
                points: ellipse.outline(OUTLINE_POINTS),
                closed: true,
                color: class_color(node.class),
                width: style.line_width,
                alpha: 0.9,
            });
        }
    }
    let edges: Vec<_> = view
        .edges
        .iter()
        .filter(|e| visible[e.subject] && visible[e.object])
        .collect();
    let pairs: Vec<(usize, usize)> = edges.iter().map(|e| (e.subject, e.object)).collect();
    let mut labels = Vec::new();
    for (edge, bend) in edges.iter().zip(curvatures(&pairs)) {
        let arrow = PredicateArrow {
            label_size: style.font_size * 0.85,
            gap: style.line_width * 3.0,
        };
        let (label, shape) =
            arrow.shapes(edge.from, edge.to, bend, edge.predicate, predicates, style);
        labels.push(label);
        shapes.push(shape);
    }
    for (node, _) in view.nodes.iter().zip(&visible).filter(|(_, v)| **v) {
        if let Some(mean) = node.mean {
            let color = class_color(node.class);
            shapes.push(Shape::Dot {
                center: mean,
                radius: style.line_width * 1.5,
                color,
            });
            labels.push(Shape::Label {
                anchor: mean + DVec2::new(0.0, -style.font_size * 1.1),
                align: Align::Center,
                text: name(classes, node.class),
                background: color,
                color: text_color_on(color),
                size: style.font_size,
            });
        }
    }
    shapes.extend(labels);
    shapes
}

/// A box of a frame's 2D scene graph.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameBox {
    /// Instance id.
    pub id: u32,
    /// Visual Genome class index.
    pub class: u32,
    /// Inclusive pixel box `x1, y1, x2, y2` as in `bb.txt`.
    pub rect: [u32; 4],
}

/// A relationship of a frame: `(subject box, object box, predicate index)`, boxes indexing the
/// frame's [`FrameBox`] list.
pub type FrameRelationship = (usize, usize, u32);

/// The shapes of a frame's 2D scene graph: each box (class colour) labelled `class id` at its
/// top-left corner, each relationship `(subject box, object box, predicate)` as a curved arrow
/// between the box centres labelled with its predicate.
#[must_use]
pub fn frame_shapes(
    boxes: &[FrameBox],
    relationships: &[FrameRelationship],
    classes: &[String],
    predicates: &[String],
    style: &Style,
) -> Vec<Shape> {
    let mut shapes = Vec::new();
    let mut labels = Vec::new();
    // Pixel k spans [k, k + 1]: an inclusive box covers [x1, x2 + 1].
    let corners = |b: &FrameBox| {
        let [x1, y1, x2, y2] = b.rect.map(f64::from);
        (DVec2::new(x1, y1), DVec2::new(x2 + 1.0, y2 + 1.0))
    };
    for b in boxes {
        let (min, max) = corners(b);
        let color = class_color(b.class);
        shapes.push(Shape::Rect {
            min,
            max,
            color,
            width: style.line_width * 0.75,
        });
        labels.push(Shape::Label {
            anchor: min + DVec2::splat(style.line_width),
            align: Align::TopLeft,
            text: format!("{} {}", name(classes, b.class), b.id),
            background: color,
            color: text_color_on(color),
            size: style.font_size * 0.85,
        });
    }
    let pairs: Vec<(usize, usize)> = relationships.iter().map(|r| (r.0, r.1)).collect();
    for (&(s, o, predicate), bend) in relationships.iter().zip(curvatures(&pairs)) {
        let (Some(subject), Some(object)) = (boxes.get(s), boxes.get(o)) else {
            continue;
        };
        let center = |b: &FrameBox| {
            let (min, max) = corners(b);
            (min + max) * 0.5
        };
        let arrow = PredicateArrow {
            label_size: style.font_size * 0.8,
            gap: style.line_width * 2.0,
        };
        let (label, shape) = arrow.shapes(
            center(subject),
            center(object),
            bend,
            predicate,
            predicates,
            style,
        );
        labels.push(label);
        shapes.push(shape);
    }
    shapes.extend(labels);
    shapes
}

/// A figure of `intrinsics`' size holding `shapes`.
#[must_use]
pub fn figure(intrinsics: &Intrinsics, shapes: Vec<Shape>) -> Figure {
    Figure {
        width: intrinsics.width,
        height: intrinsics.height,
        shapes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_bend_left_by_half_their_curvature() {
        let points = curve(DVec2::new(0.0, 0.0), DVec2::new(100.0, 0.0), 0.2);
        assert_eq!(points.len(), CURVE_POINTS + 1);
        // chord (100, 0), perp (0, 100): the middle is 0.2 / 2 * 100 = 10 pixels along +y.
        assert!((points[CURVE_POINTS / 2] - DVec2::new(50.0, 10.0)).length() < 1e-9);
        assert!((points[CURVE_POINTS] - DVec2::new(100.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn parallel_edges_get_distinct_curvatures() {
        // (0, 1) twice and (1, 0) once: both directions bend (apart, as their chords are
        // reversed); (2, 3) alone is straight, a second (2, 3) bends.
        let c = curvatures(&[(0, 1), (0, 1), (1, 0), (2, 3), (2, 3)]);
        assert_eq!(
            c,
            vec![
                CURVATURE_STEP,
                2.0 * CURVATURE_STEP,
                CURVATURE_STEP,
                0.0,
                CURVATURE_STEP
            ]
        );
    }
}
