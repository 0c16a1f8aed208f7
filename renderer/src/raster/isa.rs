//! The instruction set the CPU renderer's triangle setup and colour shading are compiled for,
//! chosen at run time.
//!
//! The build targets baseline x86-64 (SSE2), on which the lanes of `small.rs` lack 32-bit
//! integer multiplies, minima and maxima and hold four `i32` or two `f64` per instruction, and
//! the shading's lanes four `f32`. The setup (`setup::BinJob`) and the shading of a band
//! (`shade::ShadeBand`), with all they inline, are therefore also compiled for AVX2 (eight
//! `i32` or `f32`, four `f64`), and the renderer runs that copy when the CPU has it (nearly
//! every x86-64 CPU since 2013 or 2015). FMA is deliberately not enabled: Rust never fuses a
//! multiply and an add on its own, and the frames must be the same bits on every machine; both
//! copies perform the same IEEE operations in the same order, and the tests compare them.
//! `docs/cpu-renderer.md`, "Changes of 18 December, night" and "Changes of 18 December,
//! morning", has the measurements, and the compiler bug this met.
//!
//! This module is also the renderer's only home of `unsafe` code (the workspace denies it
//! elsewhere): calling the AVX2 copy, F16C's half-float conversion ([`Isa::widen_halves`]) and
//! the cache prefetch ([`prefetch`]), each with the reason it is sound.

#![expect(
    clippy::inline_always,
    reason = "`Isa::run` must put its work in the caller"
)]

/// The environment variable that forces the baseline copy (`REPLICA_SSG_CPU_ISA=baseline`).
pub(crate) const ISA_VARIABLE: &str = "REPLICA_SSG_CPU_ISA";

/// Which copy of the per-frame work runs (the field is private so that the AVX2 copy can only be
/// chosen by [`Isa::detect`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Isa {
    avx2: bool,
}

impl Isa {
    /// The build's own target (baseline x86-64, or any other architecture).
    pub(crate) const BASELINE: Self = Self { avx2: false };

    /// The best the running CPU supports: AVX2 with BMI1/2, LZCNT, POPCNT and F16C when it has
    /// them all (x86-64 only), else the baseline; the baseline also when the environment variable
    /// [`ISA_VARIABLE`] is `baseline` (to rule the AVX2 copy out when in doubt).
    pub(crate) fn detect() -> Self {
        if std::env::var_os(ISA_VARIABLE).is_some_and(|v| v == "baseline") {
            return Self::BASELINE;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("bmi1")
            && std::arch::is_x86_feature_detected!("bmi2")
            && std::arch::is_x86_feature_detected!("lzcnt")
            && std::arch::is_x86_feature_detected!("popcnt")
            && std::arch::is_x86_feature_detected!("f16c")
        {
            return Self { avx2: true };
        }
        Self::BASELINE
    }

    /// A name for reports.
    pub(crate) fn name(self) -> &'static str {
        if self.avx2 { "AVX2" } else { "baseline" }
    }

    /// Widens half floats (bits) to `f32` with F16C's `vcvtph2ps`, eight per instruction, in
    /// the AVX2 instruction set (whose CPUs all have F16C: `detect` checks it); returns
    /// `false`, writing nothing, in the baseline, where the caller widens by arithmetic
    /// (`texels::half_to_f32`). Exact for every value: a half float is an `f32`; a NaN stays a
    /// NaN (made quiet, which the shading maps to 0 as any NaN). About a tenth of the
    /// shading's time before (`docs/cpu-renderer.md`, "Changes of 18 December, day").
    #[inline(always)]
    pub(crate) fn widen_halves<const N: usize>(
        self,
        halves: &[u16; N],
        out: &mut [f32; N],
    ) -> bool {
        const { assert!(N.is_multiple_of(8), "whole vectors of eight") };
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            use std::arch::x86_64::{_mm_loadu_si128, _mm256_cvtph_ps, _mm256_storeu_ps};
            for (h, o) in halves.chunks_exact(8).zip(out.chunks_exact_mut(8)) {
                #[expect(
                    unsafe_code,
                    reason = "F16C's conversion, and the unaligned load and store it needs"
                )]
                // SAFETY: `avx2` is only set by `detect`, after checking that the CPU has F16C
                // and AVX; `h` is 8 u16 (16 bytes, the load's size) and `o` 8 f32 (32 bytes,
                // the store's), both unaligned accesses.
                unsafe {
                    let v = _mm_loadu_si128(h.as_ptr().cast());
                    _mm256_storeu_ps(o.as_mut_ptr(), _mm256_cvtph_ps(v));
                }
            }
            return true;
        }
        let _ = (halves, out);
        false
    }

    /// The bilinear footprints of eight pixels of the PTex shading, widened: for lane `j`, the
    /// texels 00, 10 (`tiles[first[j]..][..6]`) and 01, 11 (the same `row` halves further),
    /// RGB each, into `out[corner][channel][k0 + j]`, in the AVX2 instruction set: two 16-byte
    /// loads per pixel, an 8 x 8 transpose of the half floats (pixels to lanes) and F16C's
    /// widening, instead of twelve scalar loads and stores per pixel (a fifth of the shading's
    /// time, `docs/cpu-renderer.md`, "Changes of 18 December, evening"). Returns `false`,
    /// writing nothing, in the baseline or when a lane's 8 halves at `first` or at
    /// `first + row` are not all inside `tiles`; the caller then reads them one by one (the
    /// same values, `texels::half_to_f32` being exact as F16C is).
    #[inline(always)]
    pub(crate) fn widen_footprints<const N: usize>(
        self,
        tiles: &[u16],
        first: &[usize; 8],
        row: usize,
        out: &mut [[[f32; N]; 3]; 4],
        k0: usize,
    ) -> bool {
        let fits = |f: usize| {
            f.checked_add(row)
                .and_then(|f| f.checked_add(8))
                .is_some_and(|end| end <= tiles.len())
        };
        if k0.checked_add(8).is_none_or(|end| end > N) || !first.iter().all(|&f| fits(f)) {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            use std::arch::x86_64::{
                __m128i, _mm_loadu_si128, _mm_unpackhi_epi16, _mm_unpackhi_epi32,
                _mm_unpackhi_epi64, _mm_unpacklo_epi16, _mm_unpacklo_epi32, _mm_unpacklo_epi64,
                _mm256_cvtph_ps, _mm256_storeu_ps,
            };
            #[expect(
                unsafe_code,
                reason = "SSE2 loads and shuffles, F16C's conversion and AVX stores"
            )]
            // SAFETY: `avx2` is only set by `detect`, after checking that the CPU has AVX2 and
            // F16C (SSE2 is in every x86-64 CPU). Every load reads 8 u16 (16 bytes) at
            // `first[j]` or `first[j] + row`, each checked above to end inside `tiles`
            // (unaligned loads); every store writes 8 f32 at `out[c][ch][k0..k0 + 8]`, inside
            // the array since `k0 + 8 <= N` (checked above).
            unsafe {
                // Rows of 8 halves per pixel to vectors of one half of 8 pixels (halves 0 to
                // 5: r, g, b of texel x, then of x + 1).
                let transpose = |at: [usize; 8]| -> [__m128i; 6] {
                    let a = at.map(|i| _mm_loadu_si128(tiles.as_ptr().add(i).cast()));
                    let t = [
                        _mm_unpacklo_epi16(a[0], a[1]),
                        _mm_unpackhi_epi16(a[0], a[1]),
                        _mm_unpacklo_epi16(a[2], a[3]),
                        _mm_unpackhi_epi16(a[2], a[3]),
                        _mm_unpacklo_epi16(a[4], a[5]),
                        _mm_unpackhi_epi16(a[4], a[5]),
                        _mm_unpacklo_epi16(a[6], a[7]),
                        _mm_unpackhi_epi16(a[6], a[7]),
                    ];
                    let u0 = _mm_unpacklo_epi32(t[0], t[2]);
                    let u1 = _mm_unpackhi_epi32(t[0], t[2]);
                    let u2 = _mm_unpacklo_epi32(t[1], t[3]);
                    let u4 = _mm_unpacklo_epi32(t[4], t[6]);
                    let u5 = _mm_unpackhi_epi32(t[4], t[6]);
                    let u6 = _mm_unpacklo_epi32(t[5], t[7]);
                    [
                        _mm_unpacklo_epi64(u0, u4),
                        _mm_unpackhi_epi64(u0, u4),
                        _mm_unpacklo_epi64(u1, u5),
                        _mm_unpackhi_epi64(u1, u5),
                        _mm_unpacklo_epi64(u2, u6),
                        _mm_unpackhi_epi64(u2, u6),
                    ]
                };
                let rows = [transpose(*first), transpose(first.map(|f| f + row))];
                for (corner, texel) in out.iter_mut().enumerate() {
                    let (halves, x) = (&rows[corner / 2], 3 * (corner % 2));
                    for (channel, lanes) in texel.iter_mut().enumerate() {
                        let widened = _mm256_cvtph_ps(halves[x + channel]);
                        _mm256_storeu_ps(lanes.as_mut_ptr().add(k0), widened);
                    }
                }
            }
            return true;
        }
        let _ = out;
        false
    }

    /// The fields the triangle setup reads (`fx`, `fy`, `inv_w`, `sx`, `sy`, as bits, in that
    /// order) of the screen vertices `screen[index[j]]`, `j < 8`, as one array of eight lanes
    /// per field, in the AVX2 instruction set: one 32-byte load per vertex and an 8 x 8
    /// transpose, instead of five scalar loads and stores per corner (`small.rs`,
    /// `SmallTriangles::load`; `docs/cpu-renderer.md`, "Changes of 18 December, evening").
    /// `None` in the baseline, or when an index is outside `screen`.
    #[inline(always)]
    pub(crate) fn gather_screen(
        self,
        screen: &[super::bins::ScreenVertex],
        index: &[u32; 8],
    ) -> Option<[[u32; 8]; 5]> {
        if !index.iter().all(|&i| (i as usize) < screen.len()) {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            use std::arch::x86_64::{
                _mm256_loadu_ps, _mm256_permute2f128_ps, _mm256_shuffle_ps, _mm256_storeu_ps,
                _mm256_unpackhi_ps, _mm256_unpacklo_ps,
            };
            let mut out = [[0u32; 8]; 5];
            #[expect(unsafe_code, reason = "AVX loads, shuffles and stores")]
            // SAFETY: `avx2` is only set by `detect`, after checking that the CPU has AVX2.
            // Each load reads the 32 bytes of `screen[index[j]]`, inside `screen` (checked
            // above; `ScreenVertex` is `repr(C)`, 32 bytes, asserted in `bins.rs`); each store
            // writes one `[u32; 8]` of `out` (32 bytes). Unaligned accesses.
            unsafe {
                let r = index.map(|i| _mm256_loadu_ps(screen.as_ptr().add(i as usize).cast()));
                // Pairs, then quadruples of lanes per field; each 128-bit half holds fields
                // 0 to 3 (low) and 4 to 7 (high) of its vertices.
                let t = [
                    _mm256_unpacklo_ps(r[0], r[1]),
                    _mm256_unpackhi_ps(r[0], r[1]),
                    _mm256_unpacklo_ps(r[2], r[3]),
                    _mm256_unpackhi_ps(r[2], r[3]),
                    _mm256_unpacklo_ps(r[4], r[5]),
                    _mm256_unpackhi_ps(r[4], r[5]),
                    _mm256_unpacklo_ps(r[6], r[7]),
                    _mm256_unpackhi_ps(r[6], r[7]),
                ];
                // s[f]: field f (low halves) and f + 4 (high) of vertices 0 to 3, s[f + 4] of
                // vertices 4 to 7.
                let s = [
                    _mm256_shuffle_ps::<0x44>(t[0], t[2]),
                    _mm256_shuffle_ps::<0xEE>(t[0], t[2]),
                    _mm256_shuffle_ps::<0x44>(t[1], t[3]),
                    _mm256_shuffle_ps::<0xEE>(t[1], t[3]),
                    _mm256_shuffle_ps::<0x44>(t[4], t[6]),
                    _mm256_shuffle_ps::<0xEE>(t[4], t[6]),
                    _mm256_shuffle_ps::<0x44>(t[5], t[7]),
                    _mm256_shuffle_ps::<0xEE>(t[5], t[7]),
                ];
                let fields = [
                    _mm256_permute2f128_ps::<0x20>(s[3], s[7]), // 3: fx
                    _mm256_permute2f128_ps::<0x31>(s[0], s[4]), // 4: fy
                    _mm256_permute2f128_ps::<0x31>(s[1], s[5]), // 5: inv_w
                    _mm256_permute2f128_ps::<0x31>(s[2], s[6]), // 6: sx
                    _mm256_permute2f128_ps::<0x31>(s[3], s[7]), // 7: sy
                ];
                for (o, f) in out.iter_mut().zip(fields) {
                    _mm256_storeu_ps(o.as_mut_ptr().cast(), f);
                }
            }
            return Some(out);
        }
        None
    }

    /// The tone curve's final step (`texels::ToneCurve::map`) for eight values `c` in the AVX2
    /// instruction set: the bucket of each value's bits, its start count gathered from
    /// `start`, then `steps` compare-and-add steps, each gathering the next threshold (eight
    /// lookups per instruction instead of one; `docs/cpu-renderer.md`, "Changes of 18
    /// December, evening"). The count is `min(k, 255)` for `c > 0` and 0 otherwise (NaN
    /// included), as `map` gives it. `None` in the baseline, or when `start` is empty or
    /// longer than `i32` indices reach.
    #[inline(always)]
    pub(crate) fn tone_counts(
        self,
        start: &[u32],
        thresholds: &[f32; 256],
        first_bucket: u32,
        steps: usize,
        c: &[f32; 8],
    ) -> Option<[u32; 8]> {
        if start.is_empty() || i32::try_from(start.len()).is_err() {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            use std::arch::x86_64::{
                _CMP_GE_OQ, _CMP_GT_OQ, _mm256_add_epi32, _mm256_and_si256, _mm256_castps_si256,
                _mm256_cmp_ps, _mm256_i32gather_epi32, _mm256_i32gather_ps, _mm256_loadu_ps,
                _mm256_max_epu32, _mm256_min_epu32, _mm256_set1_epi32, _mm256_setzero_ps,
                _mm256_srli_epi32, _mm256_storeu_si256, _mm256_sub_epi32,
            };
            let mut out = [0u32; 8];
            #[expect(unsafe_code, reason = "AVX2 gathers, compares and integer arithmetic")]
            // SAFETY: `avx2` is only set by `detect`, after checking that the CPU has AVX2. The
            // first gather reads `start[i]` with `i` clamped to `start.len() - 1` (`start` is
            // not empty and its length fits in `i32`, checked above); the others read
            // `thresholds[k & 255]`, inside the 256 values. The load reads the 8 values of `c`,
            // the store writes the 8 of `out` (unaligned).
            unsafe {
                let values = _mm256_loadu_ps(c.as_ptr());
                let bits = _mm256_castps_si256(values);
                let one = _mm256_set1_epi32(1);
                let first = _mm256_set1_epi32(first_bucket.cast_signed());
                let last = _mm256_set1_epi32((start.len() - 1) as i32);
                // ((bits >> 15) + 1).saturating_sub(first_bucket).min(last), in u32.
                let bucket = _mm256_add_epi32(_mm256_srli_epi32::<15>(bits), one);
                let index = _mm256_min_epu32(
                    _mm256_sub_epi32(_mm256_max_epu32(bucket, first), first),
                    last,
                );
                let mut k = _mm256_i32gather_epi32::<4>(start.as_ptr().cast(), index);
                let byte = _mm256_set1_epi32(255);
                for _ in 0..steps {
                    let t =
                        _mm256_i32gather_ps::<4>(thresholds.as_ptr(), _mm256_and_si256(k, byte));
                    // `c >= t` is all ones (-1) where it holds: subtracting adds one.
                    let at_or_above = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(values, t));
                    k = _mm256_sub_epi32(k, at_or_above);
                }
                let positive =
                    _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(values, _mm256_setzero_ps()));
                let counts = _mm256_and_si256(_mm256_min_epu32(k, byte), positive);
                _mm256_storeu_si256(out.as_mut_ptr().cast(), counts);
            }
            return Some(out);
        }
        let _ = (thresholds, first_bucket, steps, c);
        None
    }

    /// Runs `work` compiled for this instruction set: its `#[inline(always)]` [`Work::run`]
    /// and the functions that one inlines are compiled into the AVX2 copy.
    #[inline(always)]
    pub(crate) fn run<W: Work>(self, work: W) -> W::Output {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            #[expect(
                unsafe_code,
                reason = "calling the AVX2 copy, after checking the CPU has it"
            )]
            // SAFETY: `avx2` is only set by `detect`, after checking at run time that the CPU has
            // every feature `with_avx2` is compiled for.
            return unsafe { with_avx2(work) };
        }
        work.run()
    }
}

/// A piece of per-frame work that [`Isa::run`] can compile for an instruction set. `run` must be
/// `#[inline(always)]` (a closure would not do: the compiler may keep its body out of line, in
/// the baseline instruction set).
pub(crate) trait Work {
    type Output;
    fn run(self) -> Self::Output;
}

/// `work`, compiled with AVX2 (and the bit-manipulation and half-float conversion extensions
/// that come with it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,lzcnt,popcnt,f16c")]
fn with_avx2<W: Work>(work: W) -> W::Output {
    work.run()
}

/// Asks the CPU to bring the cache line of `data[index]` into its caches, without waiting for
/// it: a load would hold up the instructions after it until the line arrived, a prefetch
/// retires at once, so that many misses are in flight while the work goes on
/// (`docs/cpu-renderer.md`, "Changes of 18 December, day"). An `index` beyond `data` is
/// harmless (nothing is read); on other architectures it does nothing.
#[inline(always)]
pub(crate) fn prefetch<T>(data: &[T], index: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let address = data.as_ptr().wrapping_add(index).cast::<i8>();
        #[expect(
            unsafe_code,
            reason = "`_mm_prefetch` is an SSE intrinsic, callable without unsafe only in a \
                      function compiled for SSE"
        )]
        // SAFETY: SSE is part of baseline x86-64, so the instruction exists on every CPU this
        // build runs on; `prefetcht0` reads nothing into the program and never faults, whatever
        // the address.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(address);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (data, index);
}
