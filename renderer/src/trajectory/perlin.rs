//! One-dimensional Perlin noise exactly as `noise.pnoise1` (the PyPI package `noise`, caseman)
//! computes it, including its float32 arithmetic and its gradient quirk.

/// Ken Perlin's reference permutation of 0..=255 (the table of the `noise` package).
const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// The `repeat` default of `noise.pnoise1`.
pub const PNOISE1_DEFAULT_REPEAT: i32 = 1024;

/// `noise.pnoise1(x)` with its defaults (`octaves=1, persistence=0.5, lacunarity=2.0,
/// repeat=1024, base=0`; with one octave only `repeat` and `base` matter).
///
/// The input is converted to float32 as the C extension does, and the result is the float32
/// value widened to `f64`, as Python sees it.
#[must_use]
pub fn pnoise1(x: f64) -> f64 {
    f64::from(pnoise1_f32(x as f32, PNOISE1_DEFAULT_REPEAT, 0))
}

/// The gradient of the `noise` package: `g * x` with `g = (hash & 7) + 1`, except that
/// `g = -1` (not `-g`) when `hash & 8` is set, a quirk of the library reproduced on purpose.
#[inline]
fn grad1(hash: u8, x: f32) -> f32 {
    let g = if hash & 8 != 0 {
        -1.0
    } else {
        f32::from(hash & 7) + 1.0
    };
    g * x
}

/// Single-octave `noise1(x, repeat, base)` of the `noise` package, all in float32 in the C
/// source's order of operations. `base` offsets the permutation index (0..=255 keeps it inside
/// the doubled table; larger values wrap).
#[must_use]
pub fn pnoise1_f32(x: f32, repeat: i32, base: i32) -> f32 {
    let floor = x.floor();
    let repeat = repeat.max(1);
    // C's `(int)floorf(x) % repeat`: truncating remainder, which Rust's `%` also is.
    let i = (floor as i32) % repeat;
    let ii = (i + 1) % repeat;
    let perm = |index: i32| -> u8 {
        let index = ((index & 255) + base).rem_euclid(512) as usize;
        PERMUTATION[index & 255]
    };
    let t = x - floor;
    let fade = t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let a = grad1(perm(i), t);
    let b = grad1(perm(ii), t - 1.0);
    (a + fade * (b - a)) * 0.4
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_permutation() {
        let mut seen = [false; 256];
        for &p in &PERMUTATION {
            assert!(!seen[usize::from(p)]);
            seen[usize::from(p)] = true;
        }
    }

    #[test]
    fn zero_at_integers() {
        for k in -5..50 {
            assert_eq!(pnoise1(f64::from(k)), 0.0);
        }
    }
}
