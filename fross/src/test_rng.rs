//! xorshift64*: a tiny deterministic generator for this crate's unit tests and benchmarks (the
//! benchmarks include this file with `#[path]`), so that neither needs a random-number crate.

/// xorshift64* (Vigna 2016) over a non-zero state; [`Rng::next`] gives uniform `f64` values in
/// `[0, 1)` from the top 53 bits of each output.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// The next value in `[0, 1)`.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}
