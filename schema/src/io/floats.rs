//! Python's float `repr` and C's `printf("%.*g")`, into a caller's buffer (the ascii PLY and
//! JSON writers print millions of numbers).

use std::fmt::Write as _;

/// Splits `{:e}`-style text of a finite, non-zero `f64` into its sign, its digits (no point,
/// appended to `digits`) and the decimal exponent of the first digit.
fn split_exponential(text: &str, digits: &mut String) -> (bool, i32) {
    let (negative, text) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
    digits.clear();
    digits.extend(mantissa.chars().filter(char::is_ascii_digit));
    (negative, exponent.parse().unwrap_or(0))
}

fn push_exponent(out: &mut String, exponent: i32) {
    let sign = if exponent < 0 { '-' } else { '+' };
    let _ = write!(out, "e{sign}{:02}", exponent.unsigned_abs());
}

/// Formats floats like Python and C into a caller's buffer, reusing its scratch space: no
/// allocation per number once warm (for writers of millions of numbers).
#[derive(Debug, Default)]
pub struct FloatFormatter {
    text: String,
    digits: String,
}

impl FloatFormatter {
    /// A formatter with empty scratch buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends [`python_float_repr`] of `value` to `out`.
    pub fn push_python_repr(&mut self, out: &mut String, value: f64) {
        if value.is_nan() {
            out.push_str("NaN");
            return;
        }
        if value.is_infinite() {
            out.push_str(if value > 0.0 { "Infinity" } else { "-Infinity" });
            return;
        }
        if value == 0.0 {
            out.push_str(if value.is_sign_negative() {
                "-0.0"
            } else {
                "0.0"
            });
            return;
        }
        // `{:e}` gives the shortest round-tripping digit count, but when two strings of that
        // length round-trip it may pick either; Python picks the one nearest the exact value
        // (ties to even), which is the correctly rounded string of that length.
        self.text.clear();
        let _ = write!(self.text, "{value:e}");
        split_exponential(&self.text, &mut self.digits);
        let precision = self.digits.len().saturating_sub(1);
        self.text.clear();
        let _ = write!(self.text, "{value:.precision$e}");
        let (negative, exponent) = split_exponential(&self.text, &mut self.digits);
        if negative {
            out.push('-');
        }
        if (-4..16).contains(&exponent) {
            push_fixed(out, &self.digits, exponent, true);
        } else {
            push_scientific(out, &self.digits, exponent);
        }
    }

    /// Appends [`c_format_g`] of `value` to `out`.
    pub fn push_c_format_g(&mut self, out: &mut String, value: f64, significant: usize) {
        if value.is_nan() {
            out.push_str("nan");
            return;
        }
        if value.is_infinite() {
            out.push_str(if value > 0.0 { "inf" } else { "-inf" });
            return;
        }
        let significant = significant.max(1);
        if value == 0.0 {
            out.push_str(if value.is_sign_negative() { "-0" } else { "0" });
            return;
        }
        let (negative, exponent) =
            if let Some(found) = exact_rounded_digits(value, significant, &mut self.digits) {
                found
            } else {
                self.text.clear();
                let _ = write!(
                    self.text,
                    "{value:.precision$e}",
                    precision = significant - 1
                );
                split_exponential(&self.text, &mut self.digits)
            };
        let trimmed = self.digits.trim_end_matches('0').len().max(1);
        self.digits.truncate(trimmed);
        if negative {
            out.push('-');
        }
        let limit = i32::try_from(significant).unwrap_or(i32::MAX);
        if exponent < -4 || exponent >= limit {
            push_scientific(out, &self.digits, exponent);
        } else {
            push_fixed(out, &self.digits, exponent, false);
        }
    }
}

/// The first `significant` digits of `value` correctly rounded (half to even, as glibc's
/// `printf`), computed exactly in 128-bit integers: `value = m * 2^e` is `m * 5^-e / 10^-e`.
/// Returns the sign and the decimal exponent of the first digit, with the digits in `digits`;
/// `None` when the exact value does not fit 128 bits (then the caller formats it with `std`).
/// This is the fast path for float32 values (at most 24 significant bits).
fn exact_rounded_digits(
    value: f64,
    significant: usize,
    digits: &mut String,
) -> Option<(bool, i32)> {
    const MANTISSA_BITS: u32 = 52;
    let bits = value.to_bits();
    let negative = bits >> 63 == 1;
    let biased = i32::try_from((bits >> MANTISSA_BITS) & 0x7ff).ok()?;
    let fraction = bits & ((1 << MANTISSA_BITS) - 1);
    let (mut mantissa, mut exponent) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << MANTISSA_BITS), biased - 1075)
    };
    if mantissa == 0 || significant == 0 {
        return None;
    }
    let zeros = mantissa.trailing_zeros();
    mantissa >>= zeros;
    exponent += i32::try_from(zeros).ok()?;
    // The exact value is `integer * 10^-scale`.
    let (integer, scale): (u128, i32) = if exponent >= 0 {
        let shift = u32::try_from(exponent).ok()?;
        if 64 - mantissa.leading_zeros() + shift > 127 {
            return None;
        }
        (u128::from(mantissa) << shift, 0)
    } else {
        let power = u32::try_from(-exponent).ok()?;
        let five = 5_u128.checked_pow(power)?;
        (u128::from(mantissa).checked_mul(five)?, -exponent)
    };
    digits.clear();
    let _ = write!(digits, "{integer}");
    let length = i32::try_from(digits.len()).ok()?;
    let mut first_exponent = length - 1 - scale;
    if digits.len() > significant {
        let bytes = digits.as_bytes();
        let first_dropped = bytes[significant];
        let rest_nonzero = bytes[significant + 1..].iter().any(|&b| b != b'0');
        let last_kept_odd = (bytes[significant - 1] - b'0') % 2 == 1;
        let round_up =
            first_dropped > b'5' || (first_dropped == b'5' && (rest_nonzero || last_kept_odd));
        digits.truncate(significant);
        if round_up {
            // Propagate the carry; all nines become 1 followed by zeros, one exponent up.
            let mut kept = std::mem::take(digits).into_bytes();
            let mut position = kept.len();
            loop {
                if position == 0 {
                    kept.insert(0, b'1');
                    kept.pop();
                    first_exponent += 1;
                    break;
                }
                position -= 1;
                if kept[position] == b'9' {
                    kept[position] = b'0';
                } else {
                    kept[position] += 1;
                    break;
                }
            }
            *digits = String::from_utf8(kept).ok()?;
        }
    } else {
        // Pad to `significant` digits like `{:.N$e}` does.
        while digits.len() < significant {
            digits.push('0');
        }
    }
    Some((negative, first_exponent))
}

/// Python's `repr(float)`: the shortest digits that round-trip, in fixed notation when the
/// decimal exponent is in `-4..16` (`0.0001`, `1000000000000000.0`), else scientific with at
/// least two exponent digits (`1e-05`, `1.5e+16`). `nan`, `inf` and `-inf` as Python's `json`
/// writes them (`NaN`, `Infinity`, `-Infinity`).
#[must_use]
pub fn python_float_repr(value: f64) -> String {
    let mut out = String::with_capacity(24);
    FloatFormatter::new().push_python_repr(&mut out, value);
    out
}

/// Fixed notation of `digits` x 10^(exponent - len + 1); with `force_point` an integer gets `.0`.
fn push_fixed(out: &mut String, digits: &str, exponent: i32, force_point: bool) {
    if exponent < 0 {
        out.push_str("0.");
        for _ in 0..(-exponent - 1) {
            out.push('0');
        }
        out.push_str(digits);
        return;
    }
    let integer_len = usize::try_from(exponent).unwrap_or(0) + 1;
    if digits.len() <= integer_len {
        out.push_str(digits);
        for _ in digits.len()..integer_len {
            out.push('0');
        }
        if force_point {
            out.push_str(".0");
        }
    } else {
        out.push_str(&digits[..integer_len]);
        out.push('.');
        out.push_str(&digits[integer_len..]);
    }
}

fn push_scientific(out: &mut String, digits: &str, exponent: i32) {
    out.push_str(&digits[..1]);
    if digits.len() > 1 {
        out.push('.');
        out.push_str(&digits[1..]);
    }
    push_exponent(out, exponent);
}

/// C's `printf("%.*g", significant, value)`: `significant` significant digits, trailing zeros
/// removed, scientific when the exponent is below -4 or at least `significant`. Numpy and
/// plyfile write ascii PLY floats with `%.18g`.
#[must_use]
pub fn c_format_g(value: f64, significant: usize) -> String {
    let mut out = String::with_capacity(significant + 8);
    FloatFormatter::new().push_c_format_g(&mut out, value, significant);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_repr_matches_python() {
        // Expected strings are Python 3 `repr(float(x))`.
        let cases = [
            (0.1, "0.1"),
            (1.0, "1.0"),
            (-0.0, "-0.0"),
            (100.0, "100.0"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (1.9637338866118625e-08, "1.9637338866118625e-08"),
            (-0.5351434350013733, "-0.5351434350013733"),
            (123456.789, "123456.789"),
            // Two 16-digit strings round-trip; Python takes the nearer (tie: even) one.
            // 0.95877838134765625 = 125669 / 2^17 and 0.75028228759765625 = 98341 / 2^17 (exact).
            (125_669.0 / 131_072.0, "0.9587783813476562"),
            (98_341.0 / 131_072.0, "0.7502822875976562"),
            (1e-310, "1e-310"),
            (1.7976931348623157e308, "1.7976931348623157e+308"),
        ];
        for (value, expected) in cases {
            assert_eq!(python_float_repr(value), expected, "{value:e}");
        }
    }

    #[test]
    fn c_format_g_matches_printf() {
        // Expected strings are Python `'%.18g' % x` (C printf).
        let cases = [
            (f64::from(0.158_333_33_f32), "0.158333331346511841"),
            (0.0, "0"),
            (1.0, "1"),
            (1.5, "1.5"),
            (1e-5, "1.00000000000000008e-05"),
            (1e18, "1e+18"),
            (123_456_789_012_345_680.0, "123456789012345680"),
            (-2.5, "-2.5"),
        ];
        for (value, expected) in cases {
            assert_eq!(c_format_g(value, 18), expected, "{value:e}");
        }
    }

    #[test]
    fn fast_exact_digits_agree_with_std() {
        // Compare the 128-bit fast path with std's exact formatting (the reference) on float32
        // values over many magnitudes and on a few f64 ones, at several precisions.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut digits = String::new();
        let mut num_fast = 0;
        for round in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let single = f32::from_bits((state >> 32) as u32);
            let value = if round % 10 == 0 {
                f64::from_bits(state)
            } else {
                f64::from(single)
            };
            if !value.is_finite() || value == 0.0 {
                continue;
            }
            for significant in [1_usize, 6, 17, 18] {
                if let Some((negative, exponent)) =
                    exact_rounded_digits(value, significant, &mut digits)
                {
                    num_fast += 1;
                    let reference = format!("{value:.precision$e}", precision = significant - 1);
                    let mut expected = String::new();
                    let (expected_negative, expected_exponent) =
                        split_exponential(&reference, &mut expected);
                    assert_eq!(
                        (negative, exponent, digits.as_str()),
                        (expected_negative, expected_exponent, expected.as_str()),
                        "{value:e} at {significant} digits"
                    );
                }
            }
        }
        assert!(num_fast > 10_000, "{num_fast}");
        // Expected strings are Python `'%.2g' % 0.125` etc.: ties round to even.
        assert_eq!(c_format_g(0.125, 2), "0.12");
        assert_eq!(c_format_g(0.375, 2), "0.38");
        assert_eq!(c_format_g(9.5, 1), "1e+01");
        assert_eq!(c_format_g(99.96, 3), "100");
    }
}
