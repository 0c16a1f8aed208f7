//! Kim et al.'s colour term: the densest bin of an 8 x 8 x 8 RGB histogram of a box's pixels,
//! named by the closest CSS3 colour (docs/fross-variants.md section 3.3).
//!
//! The published code calls `Hist3D(img, num_bins=8, color_space='rgb')` of the `ColorHistogram`
//! package and `webcolors` 24.11.1; only the densest bin's colour name enters the similarity
//! (`compare_color` reads `hist[0][1]`), so only that bin is computed here.

/// Bins per RGB channel (`global_sg_kim.py`: `Hist3D(img, num_bins=8, ...)`).
pub const BINS: usize = 8;
/// Target number of sampled pixels (`ColorPixels(image, num_pixels=1000)`).
pub const TARGET_PIXELS: usize = 1000;
/// Bins with fewer than this fraction of the mean count are cleared (`Hist3D(alpha=0.1)`).
pub const LOW_DENSITY_ALPHA: f32 = 0.1;

/// The 147 CSS3 colour keywords with their RGB, in `webcolors.names("css3")` order
/// (alphabetical). Data of the CSS3 colour module.
pub const CSS3_COLOURS: [(&str, [u8; 3]); 147] = [
    ("aliceblue", [240, 248, 255]),
    ("antiquewhite", [250, 235, 215]),
    ("aqua", [0, 255, 255]),
    ("aquamarine", [127, 255, 212]),
    ("azure", [240, 255, 255]),
    ("beige", [245, 245, 220]),
    ("bisque", [255, 228, 196]),
    ("black", [0, 0, 0]),
    ("blanchedalmond", [255, 235, 205]),
    ("blue", [0, 0, 255]),
    ("blueviolet", [138, 43, 226]),
    ("brown", [165, 42, 42]),
    ("burlywood", [222, 184, 135]),
    ("cadetblue", [95, 158, 160]),
    ("chartreuse", [127, 255, 0]),
    ("chocolate", [210, 105, 30]),
    ("coral", [255, 127, 80]),
    ("cornflowerblue", [100, 149, 237]),
    ("cornsilk", [255, 248, 220]),
    ("crimson", [220, 20, 60]),
    ("cyan", [0, 255, 255]),
    ("darkblue", [0, 0, 139]),
    ("darkcyan", [0, 139, 139]),
    ("darkgoldenrod", [184, 134, 11]),
    ("darkgray", [169, 169, 169]),
    ("darkgreen", [0, 100, 0]),
    ("darkgrey", [169, 169, 169]),
    ("darkkhaki", [189, 183, 107]),
    ("darkmagenta", [139, 0, 139]),
    ("darkolivegreen", [85, 107, 47]),
    ("darkorange", [255, 140, 0]),
    ("darkorchid", [153, 50, 204]),
    ("darkred", [139, 0, 0]),
    ("darksalmon", [233, 150, 122]),
    ("darkseagreen", [143, 188, 143]),
    ("darkslateblue", [72, 61, 139]),
    ("darkslategray", [47, 79, 79]),
    ("darkslategrey", [47, 79, 79]),
    ("darkturquoise", [0, 206, 209]),
    ("darkviolet", [148, 0, 211]),
    ("deeppink", [255, 20, 147]),
    ("deepskyblue", [0, 191, 255]),
    ("dimgray", [105, 105, 105]),
    ("dimgrey", [105, 105, 105]),
    ("dodgerblue", [30, 144, 255]),
    ("firebrick", [178, 34, 34]),
    ("floralwhite", [255, 250, 240]),
    ("forestgreen", [34, 139, 34]),
    ("fuchsia", [255, 0, 255]),
    ("gainsboro", [220, 220, 220]),
    ("ghostwhite", [248, 248, 255]),
    ("gold", [255, 215, 0]),
    ("goldenrod", [218, 165, 32]),
    ("gray", [128, 128, 128]),
    ("green", [0, 128, 0]),
    ("greenyellow", [173, 255, 47]),
    ("grey", [128, 128, 128]),
    ("honeydew", [240, 255, 240]),
    ("hotpink", [255, 105, 180]),
    ("indianred", [205, 92, 92]),
    ("indigo", [75, 0, 130]),
    ("ivory", [255, 255, 240]),
    ("khaki", [240, 230, 140]),
    ("lavender", [230, 230, 250]),
    ("lavenderblush", [255, 240, 245]),
    ("lawngreen", [124, 252, 0]),
    ("lemonchiffon", [255, 250, 205]),
    ("lightblue", [173, 216, 230]),
    ("lightcoral", [240, 128, 128]),
    ("lightcyan", [224, 255, 255]),
    ("lightgoldenrodyellow", [250, 250, 210]),
    ("lightgray", [211, 211, 211]),
    ("lightgreen", [144, 238, 144]),
    ("lightgrey", [211, 211, 211]),
    ("lightpink", [255, 182, 193]),
    ("lightsalmon", [255, 160, 122]),
    ("lightseagreen", [32, 178, 170]),
    ("lightskyblue", [135, 206, 250]),
    ("lightslategray", [119, 136, 153]),
    ("lightslategrey", [119, 136, 153]),
    ("lightsteelblue", [176, 196, 222]),
    ("lightyellow", [255, 255, 224]),
    ("lime", [0, 255, 0]),
    ("limegreen", [50, 205, 50]),
    ("linen", [250, 240, 230]),
    ("magenta", [255, 0, 255]),
    ("maroon", [128, 0, 0]),
    ("mediumaquamarine", [102, 205, 170]),
    ("mediumblue", [0, 0, 205]),
    ("mediumorchid", [186, 85, 211]),
    ("mediumpurple", [147, 112, 219]),
    ("mediumseagreen", [60, 179, 113]),
    ("mediumslateblue", [123, 104, 238]),
    ("mediumspringgreen", [0, 250, 154]),
    ("mediumturquoise", [72, 209, 204]),
    ("mediumvioletred", [199, 21, 133]),
    ("midnightblue", [25, 25, 112]),
    ("mintcream", [245, 255, 250]),
    ("mistyrose", [255, 228, 225]),
    ("moccasin", [255, 228, 181]),
    ("navajowhite", [255, 222, 173]),
    ("navy", [0, 0, 128]),
    ("oldlace", [253, 245, 230]),
    ("olive", [128, 128, 0]),
    ("olivedrab", [107, 142, 35]),
    ("orange", [255, 165, 0]),
    ("orangered", [255, 69, 0]),
    ("orchid", [218, 112, 214]),
    ("palegoldenrod", [238, 232, 170]),
    ("palegreen", [152, 251, 152]),
    ("paleturquoise", [175, 238, 238]),
    ("palevioletred", [219, 112, 147]),
    ("papayawhip", [255, 239, 213]),
    ("peachpuff", [255, 218, 185]),
    ("peru", [205, 133, 63]),
    ("pink", [255, 192, 203]),
    ("plum", [221, 160, 221]),
    ("powderblue", [176, 224, 230]),
    ("purple", [128, 0, 128]),
    ("red", [255, 0, 0]),
    ("rosybrown", [188, 143, 143]),
    ("royalblue", [65, 105, 225]),
    ("saddlebrown", [139, 69, 19]),
    ("salmon", [250, 128, 114]),
    ("sandybrown", [244, 164, 96]),
    ("seagreen", [46, 139, 87]),
    ("seashell", [255, 245, 238]),
    ("sienna", [160, 82, 45]),
    ("silver", [192, 192, 192]),
    ("skyblue", [135, 206, 235]),
    ("slateblue", [106, 90, 205]),
    ("slategray", [112, 128, 144]),
    ("slategrey", [112, 128, 144]),
    ("snow", [255, 250, 250]),
    ("springgreen", [0, 255, 127]),
    ("steelblue", [70, 130, 180]),
    ("tan", [210, 180, 140]),
    ("teal", [0, 128, 128]),
    ("thistle", [216, 191, 216]),
    ("tomato", [255, 99, 71]),
    ("turquoise", [64, 224, 208]),
    ("violet", [238, 130, 238]),
    ("wheat", [245, 222, 179]),
    ("white", [255, 255, 255]),
    ("whitesmoke", [245, 245, 245]),
    ("yellow", [255, 255, 0]),
    ("yellowgreen", [154, 205, 50]),
];

/// The RGB of the CSS3 colour closest to `rgb` (squared distance; the exact name if one
/// matches; on ties the alphabetically last name, as the published dictionary keyed by distance
/// keeps the last one written).
#[must_use]
pub fn closest_css3(rgb: [i64; 3]) -> [u8; 3] {
    let mut best: Option<(i64, [u8; 3])> = None;
    for (_, c) in CSS3_COLOURS {
        let d: i64 = (0..3).map(|i| (i64::from(c[i]) - rgb[i]).pow(2)).sum();
        if best.is_none_or(|(b, _)| d <= b) {
            best = Some((d, c));
        }
    }
    best.map_or([0, 0, 0], |(_, c)| c)
}

/// The colour of a crop (row-major RGB pixels, `count` of them): the mean RGB of the densest
/// bin, truncated to integers, then [`closest_css3`]. `None` for an empty crop.
#[must_use]
pub fn dominant_colour(pixels: &[[u8; 3]]) -> Option<[u8; 3]> {
    let n = pixels.len();
    if n == 0 {
        return None;
    }
    let step = (n / TARGET_PIXELS).max(1);
    // to32F: (1.0 / 255.0) * float32(img), in float32.
    let scale = (1.0f64 / 255.0) as f32;
    let sampled: Vec<[f32; 3]> = pixels
        .iter()
        .step_by(step)
        .map(|p| {
            [
                scale * f32::from(p[0]),
                scale * f32::from(p[1]),
                scale * f32::from(p[2]),
            ]
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &sampled {
        for c in 0..3 {
            lo[c] = lo[c].min(f64::from(p[c]));
            hi[c] = hi[c].max(f64::from(p[c]));
        }
    }
    let mut counts = vec![0f32; BINS * BINS * BINS];
    let mut sums = vec![[0f32; 3]; BINS * BINS * BINS];
    for p in &sampled {
        let mut id = [0usize; 3];
        for c in 0..3 {
            let range = hi[c] - lo[c];
            // (num_bins - 1) * (pixel - min) / (max - min), truncated; 0 for a zero range.
            let v = (BINS as f64 - 1.0) * (f64::from(p[c]) - lo[c]) / range;
            id[c] = if range > 0.0 {
                (v as usize).min(BINS - 1)
            } else {
                0
            };
        }
        let bin = (id[0] * BINS + id[1]) * BINS + id[2];
        counts[bin] += 1.0;
        for c in 0..3 {
            sums[bin][c] += p[c];
        }
    }
    // clipLowDensity: bins below mean * alpha are cleared (float32).
    let mean = sampled.len() as f32 / (BINS * BINS * BINS) as f32;
    let low = mean * LOW_DENSITY_ALPHA;
    // The densest bin; ties to the highest bin index (a stable ascending sort, reversed).
    let mut best: Option<(f32, usize)> = None;
    for (bin, &count) in counts.iter().enumerate() {
        if count > 0.0 && count >= low && best.is_none_or(|(b, _)| count >= b) {
            best = Some((count, bin));
        }
    }
    let (count, bin) = best?;
    let mut rgb = [0i64; 3];
    for c in 0..3 {
        let mean = (sums[bin][c] / count).clamp(0.0, 1.0);
        // (255 * colors).astype(int), in float32.
        rgb[c] = (255.0f32 * mean) as i64;
    }
    Some(closest_css3(rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn css3_names_exact_and_closest() {
        assert_eq!(CSS3_COLOURS.len(), 147);
        assert_eq!(closest_css3([255, 0, 0]), [255, 0, 0]);
        // (250, 5, 5): red (255, 0, 0) at 75 beats every other name.
        assert_eq!(closest_css3([250, 5, 5]), [255, 0, 0]);
        // aqua and cyan are both (0, 255, 255): either name gives the same RGB.
        assert_eq!(closest_css3([0, 255, 255]), [0, 255, 255]);
    }

    #[test]
    fn the_densest_bin_names_the_colour() {
        // 30 red pixels and 10 blue ones: the red bin is densest; its mean (255, 0, 0) is red.
        let mut pixels = vec![[255u8, 0, 0]; 30];
        pixels.extend(vec![[0u8, 0, 255]; 10]);
        assert_eq!(dominant_colour(&pixels), Some([255, 0, 0]));
        // A tie (20 and 20): the higher bin index wins: blue (r bin 0, b bin 7) has index 7,
        // red (r bin 7, b bin 0) has index 7 * 64 = 448.
        let mut tie = vec![[255u8, 0, 0]; 20];
        tie.extend(vec![[0u8, 0, 255]; 20]);
        assert_eq!(dominant_colour(&tie), Some([255, 0, 0]));
        // One colour: every channel range is 0, all pixels in bin 0; grey 128 is "gray".
        assert_eq!(
            dominant_colour(&[[128, 128, 128]; 5]),
            Some([128, 128, 128])
        );
        assert_eq!(dominant_colour(&[]), None);
    }
}
