//! Four `f64` lanes computed side by side: the arithmetic the pair kernels are written in.
//!
//! [`Lanes`] is implemented twice: [`Portable`], an array whose operations run lane by lane
//! in the order written (what the build target's baseline instruction set makes of it:
//! SSE2 pairs on x86-64, scalar code elsewhere), and, on x86-64, `Avx2`, one 256-bit
//! register. Every operation is one IEEE-754 operation per lane (no fused multiply-add, no
//! reassociation) with the same rule for the edge cases (`max`/`min` return the second
//! operand unless the first compares greater/less, as `maxpd`/`minpd` do), so the two give
//! the same bits (tested in `tests/lanes.rs`). [`run`] runs a [`WithLanes`] job with the
//! widest implementation the processor has, detected at run time.
//!
//! This is the one module of the crate with `unsafe` code: the AVX2 intrinsics and the
//! run-time switch into code compiled for AVX2. Each block states why it is sound.
#![allow(unsafe_code)]

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Lanes per value.
pub const WIDTH: usize = 4;

/// Four `f64` lanes (see the module docs for the contract every implementation keeps).
pub trait Lanes: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> {
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// The lanes from an array.
    fn from_array(a: [f64; WIDTH]) -> Self;
    /// The lanes as an array.
    fn to_array(self) -> [f64; WIDTH];
    /// √x per lane.
    fn sqrt(self) -> Self;
    /// `self > other ? self : other` per lane.
    fn max(self, other: Self) -> Self;
    /// `self < other ? self : other` per lane.
    fn min(self, other: Self) -> Self;
    /// `self > bound ? then : otherwise` per lane.
    fn select_gt(self, bound: Self, then: Self, otherwise: Self) -> Self;
    /// `self < bound ? then : otherwise` per lane.
    fn select_lt(self, bound: Self, then: Self, otherwise: Self) -> Self;
    /// Lane k of value f = field `fields[f]` of record `group[k]` (clamped to the last
    /// record) of `records`.
    fn gather<const N: usize>(records: &Records<'_, N>, group: &[u32; WIDTH]) -> [Self; N];
    /// Lane k of value f = value f of record `group[k]` (clamped to the last record) of
    /// `records`, for the first `N` values of every record: the values [`Lanes::gather`]
    /// with fields `0..N` reads, loaded a whole record at a time and transposed (on AVX2,
    /// `N / 4` loads per partner and two shuffle steps instead of `N` gathers).
    fn load_records<const N: usize>(records: &Leading<'_, N>, group: &[u32; WIDTH]) -> [Self; N];
    /// `window[slots[k]][c] += t[c]ₖ · scale[c]` for every lane k (in lane order) and
    /// component c.
    fn scatter_add(window: &mut [[f64; WIDTH]], slots: [usize; WIDTH], t: [Self; WIDTH], scale: [f64; WIDTH]);
    /// Writes `base + k` for every lane k with `self < bound` to the front of `out`, in lane
    /// order, and returns how many (what lies beyond them in `out` is unspecified). Panics
    /// unless `out` holds at least [`WIDTH`] values.
    fn compact_less(self, bound: Self, base: u32, out: &mut [u32]) -> usize;
    /// Applies `f` to each lane (for models without a lane form of their own).
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.to_array();
        Self::from_array([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
}

/// A table of records of `stride` values each, and the fields of a record that
/// [`Lanes::gather`] reads (checked once here, so a gather needs no check of its own).
#[derive(Debug, Clone, Copy)]
pub struct Records<'a, const N: usize> {
    data: &'a [f64],
    records: usize,
    stride: usize,
    fields: [usize; N],
}

impl<'a, const N: usize> Records<'a, N> {
    /// The whole records of `data` (a trailing partial record is ignored). Panics if there
    /// are none, a field is not below `stride`, or the table has 2³¹ values or more.
    pub fn new(data: &'a [f64], stride: usize, fields: [usize; N]) -> Self {
        assert!(stride > 0 && fields.iter().all(|&f| f < stride), "every field must lie inside a record");
        Self { data, records: whole_records(data, stride), stride, fields }
    }
}

/// The whole records of `stride` values in `data`. Panics if there are none or the table has
/// 2³¹ values or more (the gathers' offsets are 32-bit).
fn whole_records(data: &[f64], stride: usize) -> usize {
    let records = data.len() / stride;
    assert!(records > 0 && records * stride <= i32::MAX as usize, "the table must hold 1 to 2^31 − 1 values");
    records
}

/// A table of records of `stride` values each of which [`Lanes::load_records`] reads the
/// first `N` (checked once here: `N` a multiple of [`WIDTH`] and at most `stride`).
#[derive(Debug, Clone, Copy)]
pub struct Leading<'a, const N: usize> {
    data: &'a [f64],
    records: usize,
    stride: usize,
}

impl<'a, const N: usize> Leading<'a, N> {
    /// The whole records of `data` (a trailing partial record is ignored). Panics if there
    /// are none, `N` is not a multiple of [`WIDTH`] or exceeds `stride`, or the table has
    /// 2³¹ values or more.
    pub fn new(data: &'a [f64], stride: usize) -> Self {
        assert!(N > 0 && N % WIDTH == 0 && N <= stride, "the values read must be whole groups inside a record");
        Self { data, records: whole_records(data, stride), stride }
    }

    /// Offset of the first value of record `group[k]` (clamped to the last record).
    #[inline(always)]
    fn offsets(&self, group: &[u32; WIDTH]) -> [usize; WIDTH] {
        std::array::from_fn(|k| (group[k] as usize).min(self.records - 1) * self.stride)
    }
}

/// Work generic over the [`Lanes`] implementation, run by [`run`].
pub trait WithLanes {
    /// What the work returns.
    type Output;
    /// Runs the work with lanes `L` (implementations should be `#[inline(always)]`, so the
    /// body is compiled for the instruction set of `L`).
    fn run<L: Lanes>(self) -> Self::Output;
}

/// Which [`Lanes`] implementation [`run`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LanePath {
    /// The widest the processor has (AVX2 where detected at run time, else [`Portable`]).
    #[default]
    Detect,
    /// [`Portable`], the reference the detected path is tested against, bit for bit.
    Portable,
}

/// Whether [`run`] with [`LanePath::Detect`] uses AVX2 on this processor.
pub fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs `job` with the lanes `path` names.
#[inline]
pub fn run<T: WithLanes>(path: LanePath, job: T) -> T::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if path == LanePath::Detect && wide_available() {
            // SAFETY: the processor supports AVX2 (detected just above), the one condition
            // under which a `target_feature(enable = "avx2")` function may be called.
            return unsafe { run_avx2(job) };
        }
    }
    let _ = path;
    job.run::<Portable>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<T: WithLanes>(job: T) -> T::Output {
    job.run::<Avx2>()
}

/// The lanes as an array, one operation per lane in lane order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Portable(pub [f64; WIDTH]);

macro_rules! portable_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Portable {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Portable([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2], self.0[3] $op o.0[3]])
            }
        }
    };
}
portable_op!(Add, add, +);
portable_op!(Sub, sub, -);
portable_op!(Mul, mul, *);
portable_op!(Div, div, /);

impl Neg for Portable {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Portable(self.0.map(|x| -x))
    }
}

impl Lanes for Portable {
    #[inline(always)]
    fn compact_less(self, bound: Self, base: u32, out: &mut [u32]) -> usize {
        let out = &mut out[..WIDTH];
        let mut found = 0;
        for k in 0..WIDTH {
            out[found] = base.wrapping_add(k as u32);
            found += usize::from(self.0[k] < bound.0[k]);
        }
        found
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Portable([x; WIDTH])
    }
    #[inline(always)]
    fn from_array(a: [f64; WIDTH]) -> Self {
        Portable(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; WIDTH] {
        self.0
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Portable(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Portable(std::array::from_fn(|k| if self.0[k] > o.0[k] { self.0[k] } else { o.0[k] }))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Portable(std::array::from_fn(|k| if self.0[k] < o.0[k] { self.0[k] } else { o.0[k] }))
    }
    #[inline(always)]
    fn select_gt(self, bound: Self, then: Self, otherwise: Self) -> Self {
        Portable(std::array::from_fn(|k| if self.0[k] > bound.0[k] { then.0[k] } else { otherwise.0[k] }))
    }
    #[inline(always)]
    fn select_lt(self, bound: Self, then: Self, otherwise: Self) -> Self {
        Portable(std::array::from_fn(|k| if self.0[k] < bound.0[k] { then.0[k] } else { otherwise.0[k] }))
    }
    #[inline(always)]
    fn gather<const N: usize>(records: &Records<'_, N>, group: &[u32; WIDTH]) -> [Self; N] {
        let at: [usize; WIDTH] = std::array::from_fn(|k| (group[k] as usize).min(records.records - 1) * records.stride);
        std::array::from_fn(|f| Portable(std::array::from_fn(|k| records.data[at[k] + records.fields[f]])))
    }
    #[inline(always)]
    fn load_records<const N: usize>(records: &Leading<'_, N>, group: &[u32; WIDTH]) -> [Self; N] {
        let at = records.offsets(group);
        std::array::from_fn(|f| Portable(std::array::from_fn(|k| records.data[at[k] + f])))
    }
    #[inline(always)]
    fn scatter_add(window: &mut [[f64; WIDTH]], slots: [usize; WIDTH], t: [Self; WIDTH], scale: [f64; WIDTH]) {
        for k in 0..WIDTH {
            let w = &mut window[slots[k]];
            for c in 0..WIDTH {
                w[c] += t[c].0[k] * scale[c];
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Lanes, Leading, Records, WIDTH};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// For each 4-bit lane mask, the byte shuffle that moves the 32-bit values of the set
    /// lanes to the front, in lane order (the rest zeroed).
    const COMPACT: [[u8; 16]; 16] = {
        let mut table = [[0x80u8; 16]; 16];
        let mut mask = 0;
        while mask < 16 {
            let (mut lane, mut at) = (0, 0);
            while lane < 4 {
                if mask & (1 << lane) != 0 {
                    let mut byte = 0;
                    while byte < 4 {
                        table[mask][4 * at + byte] = (4 * lane + byte) as u8;
                        byte += 1;
                    }
                    at += 1;
                }
                lane += 1;
            }
            mask += 1;
        }
        table
    };

    /// Four lanes in one AVX2 register. Values of this type exist only inside [`super::run`]
    /// after AVX2 was detected (nothing else constructs one), which is what makes the
    /// intrinsics below sound to call.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2(__m256d);

    macro_rules! avx2_op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for Avx2 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    // SAFETY: an `Avx2` value exists only on a processor with AVX2 (type docs).
                    Avx2(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    avx2_op!(Add, add, _mm256_add_pd);
    avx2_op!(Sub, sub, _mm256_sub_pd);
    avx2_op!(Mul, mul, _mm256_mul_pd);
    avx2_op!(Div, div, _mm256_div_pd);

    impl Neg for Avx2 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            // SAFETY: as for the arithmetic above; flips the sign bit like `-x`.
            Avx2(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Lanes for Avx2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: an `Avx2` value is only made on a processor with AVX2 (type docs).
            Avx2(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn from_array(a: [f64; WIDTH]) -> Self {
            // SAFETY: as above; the load reads the four values of `a`.
            Avx2(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn to_array(self) -> [f64; WIDTH] {
            let mut a = [0.0; WIDTH];
            // SAFETY: as above; the store writes the four values of `a`.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: as above.
            Avx2(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: as above. `maxpd` returns the second operand unless the first is greater.
            Avx2(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: as above. `minpd` returns the second operand unless the first is less.
            Avx2(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn select_gt(self, bound: Self, then: Self, otherwise: Self) -> Self {
            // SAFETY: as above. Ordered, non-signalling `>`: false for NaN, as in Rust.
            Avx2(unsafe { _mm256_blendv_pd(otherwise.0, then.0, _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, bound.0)) })
        }
        #[inline(always)]
        fn select_lt(self, bound: Self, then: Self, otherwise: Self) -> Self {
            // SAFETY: as above. Ordered, non-signalling `<`.
            Avx2(unsafe { _mm256_blendv_pd(otherwise.0, then.0, _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, bound.0)) })
        }
        #[inline(always)]
        fn gather<const N: usize>(records: &Records<'_, N>, group: &[u32; WIDTH]) -> [Self; N] {
            // SAFETY: as above for AVX2. The indices are clamped to `records − 1` (unsigned)
            // and scaled by `stride`, and every field is below `stride` (checked by
            // `Records::new`), so each address read is below `records · stride ≤ data.len()`
            // (which also keeps the 32-bit offsets from overflowing).
            unsafe {
                let i = _mm_loadu_si128(group.as_ptr().cast());
                let i = _mm_min_epu32(i, _mm_set1_epi32((records.records - 1) as i32));
                let at = _mm_mullo_epi32(i, _mm_set1_epi32(records.stride as i32));
                let base = records.data.as_ptr();
                let mut out = [Avx2(_mm256_setzero_pd()); N];
                for f in 0..N {
                    out[f] = Avx2(_mm256_i32gather_pd::<8>(base.add(records.fields[f]), at));
                }
                out
            }
        }
        #[inline(always)]
        fn load_records<const N: usize>(records: &Leading<'_, N>, group: &[u32; WIDTH]) -> [Self; N] {
            let at = records.offsets(group);
            // SAFETY: as above for AVX2. Each load reads values `at[k] + 4q .. at[k] + 4q + 4`
            // with 4q + 4 ≤ N ≤ stride (checked by `Leading::new`), and `at[k]` is a clamped
            // record index times the stride, so every value read is below
            // `records · stride ≤ data.len()`.
            unsafe {
                let base = records.data.as_ptr();
                let mut out = [Avx2(_mm256_setzero_pd()); N];
                for q in 0..N / WIDTH {
                    let r: [__m256d; WIDTH] = std::array::from_fn(|k| _mm256_loadu_pd(base.add(at[k] + WIDTH * q)));
                    // Transpose: value 4q + c of record k to lane k of out[4q + c].
                    let lo01 = _mm256_unpacklo_pd(r[0], r[1]); // r0[0] r1[0] r0[2] r1[2]
                    let hi01 = _mm256_unpackhi_pd(r[0], r[1]); // r0[1] r1[1] r0[3] r1[3]
                    let lo23 = _mm256_unpacklo_pd(r[2], r[3]);
                    let hi23 = _mm256_unpackhi_pd(r[2], r[3]);
                    out[WIDTH * q] = Avx2(_mm256_permute2f128_pd::<0x20>(lo01, lo23));
                    out[WIDTH * q + 1] = Avx2(_mm256_permute2f128_pd::<0x20>(hi01, hi23));
                    out[WIDTH * q + 2] = Avx2(_mm256_permute2f128_pd::<0x31>(lo01, lo23));
                    out[WIDTH * q + 3] = Avx2(_mm256_permute2f128_pd::<0x31>(hi01, hi23));
                }
                out
            }
        }
        #[inline(always)]
        fn compact_less(self, bound: Self, base: u32, out: &mut [u32]) -> usize {
            let out = &mut out[..WIDTH];
            // SAFETY: as above for AVX2 (SSSE3's shuffle included); the store writes the four
            // values of `out`, whose length was just checked.
            unsafe {
                let mask = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, bound.0)) as usize;
                let ranks = _mm_add_epi32(_mm_set1_epi32(base as i32), _mm_setr_epi32(0, 1, 2, 3));
                let packed = _mm_shuffle_epi8(ranks, _mm_loadu_si128(COMPACT[mask].as_ptr().cast()));
                _mm_storeu_si128(out.as_mut_ptr().cast(), packed);
                mask.count_ones() as usize
            }
        }
        #[inline(always)]
        fn scatter_add(window: &mut [[f64; WIDTH]], slots: [usize; WIDTH], t: [Self; WIDTH], scale: [f64; WIDTH]) {
            // SAFETY: as above; the loads and stores touch `window[slots[k]]`, bounds-checked
            // by the indexing.
            unsafe {
                // Transpose: rows c (components over lanes) to rows k (lanes over components).
                let t01lo = _mm256_unpacklo_pd(t[0].0, t[1].0); // t0k0 t1k0 t0k2 t1k2
                let t01hi = _mm256_unpackhi_pd(t[0].0, t[1].0); // t0k1 t1k1 t0k3 t1k3
                let t23lo = _mm256_unpacklo_pd(t[2].0, t[3].0);
                let t23hi = _mm256_unpackhi_pd(t[2].0, t[3].0);
                let lanes = [
                    _mm256_permute2f128_pd::<0x20>(t01lo, t23lo),
                    _mm256_permute2f128_pd::<0x20>(t01hi, t23hi),
                    _mm256_permute2f128_pd::<0x31>(t01lo, t23lo),
                    _mm256_permute2f128_pd::<0x31>(t01hi, t23hi),
                ];
                let scale = _mm256_loadu_pd(scale.as_ptr());
                for k in 0..WIDTH {
                    let w = &mut window[slots[k]];
                    let v = _mm256_add_pd(_mm256_loadu_pd(w.as_ptr()), _mm256_mul_pd(lanes[k], scale));
                    _mm256_storeu_pd(w.as_mut_ptr(), v);
                }
            }
        }
    }
}
