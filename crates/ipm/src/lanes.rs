//! Two contacts at once (docs/ipm.md §4, "Its uniform path"): the per-contact arithmetic of
//! the grouped kernel written once over a [`Lane`], which is one contact's `f64` or two
//! contacts' [`F2`] side by side.
//!
//! `F2`'s operations are those of `f64` on each lane, so a contact computed in a lane of an
//! `F2` gets the bits it gets alone; the compiler maps them onto the two-wide vector
//! instructions every x86-64 processor has (SSE2; NEON on aarch64), which halves the
//! arithmetic of the hot loops without a runtime dispatch.

use std::ops::{Add, Div, Mul, Sub};

/// One contact's value (`f64`) or two contacts' values in lanes (`F2`).
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// `N` consecutive entries of `v` from `at` for the first lane, from `at + stride` for
    /// the second.
    fn load<const N: usize>(v: &[f64], at: usize, stride: usize) -> [Self; N];
    /// The inverse of [`Lane::load`].
    fn store<const N: usize>(x: &[Self; N], v: &mut [f64], at: usize, stride: usize);
    /// An `LDLᵀ` pivot `d` of sign `sg` checked lane by lane: where `d` is NaN or
    /// `d sg ≤ eps` it becomes `sg δ`; with the number of lanes replaced.
    fn pivot(d: Self, sg: f64, eps: f64, delta: f64) -> (Self, usize);
    /// `new` in the lanes where `f ≠ 0` (NaN included), `old` elsewhere: the lane-by-lane
    /// `if f != 0.0 { new } else { old }`.
    fn where_nonzero(f: Self, new: Self, old: Self) -> Self;
    /// `√p` in the lanes where `p > 0`, 0 elsewhere (NaN included).
    fn sqrt_positive(p: Self) -> Self;
    /// `√x` lane by lane.
    fn sqrt(x: Self) -> Self;
    /// Whether every lane is `> 0` (false for NaN).
    fn all_positive(x: Self) -> bool;
    /// Whether every lane is finite.
    fn all_finite(x: Self) -> bool;
    /// `a < b ? yes : no` lane by lane (false for NaN, as the scalar comparison).
    fn sel_lt(a: Self, b: Self, yes: Self, no: Self) -> Self;
    /// `a ≤ b ? yes : no` lane by lane.
    fn sel_le(a: Self, b: Self, yes: Self, no: Self) -> Self;
    /// `a > b ? yes : no` lane by lane.
    fn sel_gt(a: Self, b: Self, yes: Self, no: Self) -> Self;
    /// `−x` (the sign flipped, as unary minus: not `0 − x`).
    fn neg(x: Self) -> Self;
    /// `|x|`.
    fn abs(x: Self) -> Self;
    /// `f64::signum` lane by lane (±1 by the sign bit, NaN for NaN).
    fn signum(x: Self) -> Self;
    /// `f64::min` lane by lane.
    fn min(a: Self, b: Self) -> Self;
    /// The lanes in order (one contact, then the next).
    fn each(x: Self, f: impl FnMut(f64));
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn load<const N: usize>(v: &[f64], at: usize, _: usize) -> [f64; N] {
        v[at..at + N].try_into().expect("chunk of N")
    }
    #[inline(always)]
    fn store<const N: usize>(x: &[f64; N], v: &mut [f64], at: usize, _: usize) {
        v[at..at + N].copy_from_slice(x);
    }
    #[inline(always)]
    fn pivot(d: f64, sg: f64, eps: f64, delta: f64) -> (f64, usize) {
        if d.is_nan() || d * sg <= eps {
            (sg * delta, 1)
        } else {
            (d, 0)
        }
    }
    #[inline(always)]
    fn where_nonzero(f: f64, new: f64, old: f64) -> f64 {
        if f != 0.0 { new } else { old }
    }
    #[inline(always)]
    fn sqrt_positive(p: f64) -> f64 {
        if p > 0.0 { p.sqrt() } else { 0.0 }
    }
    #[inline(always)]
    fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    fn all_positive(x: f64) -> bool {
        x > 0.0
    }
    #[inline(always)]
    fn all_finite(x: f64) -> bool {
        x.is_finite()
    }
    #[inline(always)]
    fn sel_lt(a: f64, b: f64, yes: f64, no: f64) -> f64 {
        if a < b { yes } else { no }
    }
    #[inline(always)]
    fn sel_le(a: f64, b: f64, yes: f64, no: f64) -> f64 {
        if a <= b { yes } else { no }
    }
    #[inline(always)]
    fn sel_gt(a: f64, b: f64, yes: f64, no: f64) -> f64 {
        if a > b { yes } else { no }
    }
    #[inline(always)]
    fn neg(x: f64) -> f64 {
        -x
    }
    #[inline(always)]
    fn abs(x: f64) -> f64 {
        x.abs()
    }
    #[inline(always)]
    fn signum(x: f64) -> f64 {
        x.signum()
    }
    #[inline(always)]
    fn min(a: f64, b: f64) -> f64 {
        a.min(b)
    }
    #[inline(always)]
    fn each(x: f64, mut f: impl FnMut(f64)) {
        f(x)
    }
}

/// Two lanes of `f64`: an SSE2 register on x86-64 (every x86-64 processor has SSE2), a pair
/// elsewhere (and on x86-64 with the feature `portable-lanes`, with which `.ci/run` tests
/// the portable code). The register keeps the compiler from regrouping the lanes: given a pair of
/// plain `f64`s it paired one contact's neighbouring entries instead, and shuffled between
/// the two groupings (more instructions than one contact at a time, measured).
#[derive(Clone, Copy, Debug)]
pub(crate) struct F2(Pair);

#[cfg(all(target_arch = "x86_64", not(feature = "portable-lanes")))]
type Pair = std::arch::x86_64::__m128d;
#[cfg(any(not(target_arch = "x86_64"), feature = "portable-lanes"))]
type Pair = [f64; 2];

#[cfg(all(target_arch = "x86_64", not(feature = "portable-lanes")))]
mod sse2 {
    //! `F2` on SSE2. SAFETY (every `unsafe` block): SSE2 is part of the x86-64 target's
    //! baseline, so these instructions exist on every processor the binary runs on; none
    //! of them takes a pointer.
    use super::F2;
    use std::arch::x86_64::*;

    impl F2 {
        /// `yes` where `mask` is set, `no` elsewhere.
        #[inline(always)]
        fn blend(mask: __m128d, yes: F2, no: F2) -> F2 {
            F2(unsafe { _mm_or_pd(_mm_and_pd(mask, yes.0), _mm_andnot_pd(mask, no.0)) })
        }
        #[inline(always)]
        pub(crate) fn pivot(d: F2, sg: f64, eps: f64, delta: f64) -> (F2, usize) {
            // kept where d sg > eps (false for NaN): the negation of the scalar test
            let keep = unsafe { _mm_cmpgt_pd((d * F2::new(sg, sg)).0, _mm_set1_pd(eps)) };
            let kept = unsafe { _mm_movemask_pd(keep) }.count_ones() as usize;
            let replaced = F2::new(sg * delta, sg * delta);
            (F2::blend(keep, d, replaced), 2 - kept)
        }
        #[inline(always)]
        pub(crate) fn where_nonzero(f: F2, new: F2, old: F2) -> F2 {
            // f ≠ 0 is true for NaN, as in the scalar test
            let nz = unsafe { _mm_cmpneq_pd(f.0, _mm_setzero_pd()) };
            F2::blend(nz, new, old)
        }
        #[inline(always)]
        pub(crate) fn sqrt_positive(p: F2) -> F2 {
            let pos = unsafe { _mm_cmpgt_pd(p.0, _mm_setzero_pd()) };
            // √ of the positive lanes only: the others are 0 whatever √ gives
            F2(unsafe { _mm_and_pd(pos, _mm_sqrt_pd(p.0)) })
        }
        #[inline(always)]
        pub(crate) fn sqrt(x: F2) -> F2 {
            F2(unsafe { _mm_sqrt_pd(x.0) })
        }
        #[inline(always)]
        pub(crate) fn all_positive(x: F2) -> bool {
            unsafe { _mm_movemask_pd(_mm_cmpgt_pd(x.0, _mm_setzero_pd())) == 0b11 }
        }
        #[inline(always)]
        pub(crate) fn all_finite(x: F2) -> bool {
            x.lanes().iter().all(|v| v.is_finite())
        }
        #[inline(always)]
        pub(crate) fn sel_lt(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2::blend(unsafe { _mm_cmplt_pd(a.0, b.0) }, yes, no)
        }
        #[inline(always)]
        pub(crate) fn lt_min(a: F2, b: F2) -> F2 {
            // MINPD is `a < b ? a : b` lane by lane: `sel_lt(a, b, a, b)` in one instruction
            F2(unsafe { _mm_min_pd(a.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn gt_max(a: F2, b: F2) -> F2 {
            // MAXPD is `a > b ? a : b` lane by lane: `sel_gt(a, b, a, b)`
            F2(unsafe { _mm_max_pd(a.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn sel_le(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2::blend(unsafe { _mm_cmple_pd(a.0, b.0) }, yes, no)
        }
        #[inline(always)]
        pub(crate) fn sel_gt(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2::blend(unsafe { _mm_cmpgt_pd(a.0, b.0) }, yes, no)
        }
        #[inline(always)]
        pub(crate) fn neg(x: F2) -> F2 {
            F2(unsafe { _mm_xor_pd(x.0, _mm_set1_pd(-0.0)) })
        }
        #[inline(always)]
        pub(crate) fn abs(x: F2) -> F2 {
            F2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), x.0) })
        }
        #[inline(always)]
        pub(crate) fn signum(x: F2) -> F2 {
            // ±1 with x's sign bit; x itself where it is NaN
            let one = unsafe { _mm_or_pd(_mm_and_pd(x.0, _mm_set1_pd(-0.0)), _mm_set1_pd(1.0)) };
            F2::blend(unsafe { _mm_cmpunord_pd(x.0, x.0) }, x, F2(one))
        }
    }

    impl F2 {
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F2 {
            F2(unsafe { _mm_set_pd(b, a) })
        }
        #[inline(always)]
        pub(crate) fn lanes(self) -> [f64; 2] {
            unsafe {
                [
                    _mm_cvtsd_f64(self.0),
                    _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
                ]
            }
        }
    }

    macro_rules! lanewise {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    lanewise!(Add, add, _mm_add_pd);
    lanewise!(Sub, sub, _mm_sub_pd);
    lanewise!(Mul, mul, _mm_mul_pd);
    lanewise!(Div, div, _mm_div_pd);
}

#[cfg(any(not(target_arch = "x86_64"), feature = "portable-lanes"))]
mod pair {
    use super::{F2, Lane};

    impl F2 {
        #[inline(always)]
        pub(crate) fn pivot(d: F2, sg: f64, eps: f64, delta: f64) -> (F2, usize) {
            let (a, i) = f64::pivot(d.0[0], sg, eps, delta);
            let (b, j) = f64::pivot(d.0[1], sg, eps, delta);
            (F2([a, b]), i + j)
        }
        #[inline(always)]
        pub(crate) fn where_nonzero(f: F2, new: F2, old: F2) -> F2 {
            F2([
                f64::where_nonzero(f.0[0], new.0[0], old.0[0]),
                f64::where_nonzero(f.0[1], new.0[1], old.0[1]),
            ])
        }
        #[inline(always)]
        pub(crate) fn sqrt_positive(p: F2) -> F2 {
            F2(p.0.map(f64::sqrt_positive))
        }
        #[inline(always)]
        pub(crate) fn sqrt(x: F2) -> F2 {
            F2(x.0.map(f64::sqrt))
        }
        #[inline(always)]
        pub(crate) fn all_positive(x: F2) -> bool {
            x.0.iter().all(|&v| f64::all_positive(v))
        }
        #[inline(always)]
        pub(crate) fn all_finite(x: F2) -> bool {
            x.0.iter().all(|v| v.is_finite())
        }
        #[inline(always)]
        pub(crate) fn sel_lt(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2(std::array::from_fn(|i| {
                f64::sel_lt(a.0[i], b.0[i], yes.0[i], no.0[i])
            }))
        }
        #[inline(always)]
        pub(crate) fn lt_min(a: F2, b: F2) -> F2 {
            F2::sel_lt(a, b, a, b)
        }
        #[inline(always)]
        pub(crate) fn gt_max(a: F2, b: F2) -> F2 {
            F2::sel_gt(a, b, a, b)
        }
        #[inline(always)]
        pub(crate) fn sel_le(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2(std::array::from_fn(|i| {
                f64::sel_le(a.0[i], b.0[i], yes.0[i], no.0[i])
            }))
        }
        #[inline(always)]
        pub(crate) fn sel_gt(a: F2, b: F2, yes: F2, no: F2) -> F2 {
            F2(std::array::from_fn(|i| {
                f64::sel_gt(a.0[i], b.0[i], yes.0[i], no.0[i])
            }))
        }
        #[inline(always)]
        pub(crate) fn neg(x: F2) -> F2 {
            F2(x.0.map(|v| -v))
        }
        #[inline(always)]
        pub(crate) fn abs(x: F2) -> F2 {
            F2(x.0.map(f64::abs))
        }
        #[inline(always)]
        pub(crate) fn signum(x: F2) -> F2 {
            F2(x.0.map(f64::signum))
        }
    }

    impl F2 {
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F2 {
            F2([a, b])
        }
        #[inline(always)]
        pub(crate) fn lanes(self) -> [f64; 2] {
            self.0
        }
    }

    macro_rules! lanewise {
        ($tr:ident, $f:ident, $op:tt) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
                }
            }
        };
    }
    lanewise!(Add, add, +);
    lanewise!(Sub, sub, -);
    lanewise!(Mul, mul, *);
    lanewise!(Div, div, /);
}

/// `fn f(args) -> R { F2::f(args) }` for the `Lane` operations that each processor's `F2`
/// implements itself (`sse2`, `pair`).
macro_rules! delegate {
    ($($f:ident($($a:ident: $t:ty),*) -> $r:ty;)*) => {
        $(
            #[inline(always)]
            fn $f($($a: $t),*) -> $r {
                F2::$f($($a),*)
            }
        )*
    };
}

impl Lane for F2 {
    // the operations with an instruction of their own: the processor's `F2` above
    delegate! {
        pivot(d: F2, sg: f64, eps: f64, delta: f64) -> (F2, usize);
        where_nonzero(f: F2, new: F2, old: F2) -> F2;
        sqrt_positive(p: F2) -> F2;
        sqrt(x: F2) -> F2;
        all_positive(x: F2) -> bool;
        all_finite(x: F2) -> bool;
        sel_lt(a: F2, b: F2, yes: F2, no: F2) -> F2;
        sel_le(a: F2, b: F2, yes: F2, no: F2) -> F2;
        sel_gt(a: F2, b: F2, yes: F2, no: F2) -> F2;
        neg(x: F2) -> F2;
        abs(x: F2) -> F2;
        signum(x: F2) -> F2;
    }
    #[inline(always)]
    fn splat(v: f64) -> F2 {
        F2::new(v, v)
    }
    #[inline(always)]
    fn load<const N: usize>(v: &[f64], at: usize, stride: usize) -> [F2; N] {
        let (a, b) = (&v[at..at + N], &v[at + stride..at + stride + N]);
        std::array::from_fn(|i| F2::new(a[i], b[i]))
    }
    #[inline(always)]
    fn min(a: F2, b: F2) -> F2 {
        // f64::min per lane: its NaN and signed-zero rules exactly
        let (a, b) = (a.lanes(), b.lanes());
        F2::new(a[0].min(b[0]), a[1].min(b[1]))
    }
    #[inline(always)]
    fn each(x: F2, mut f: impl FnMut(f64)) {
        let [a, b] = x.lanes();
        f(a);
        f(b);
    }
    #[inline(always)]
    fn store<const N: usize>(x: &[F2; N], v: &mut [f64], at: usize, stride: usize) {
        let l: [[f64; 2]; N] = x.map(F2::lanes);
        for (o, x) in v[at..at + N].iter_mut().zip(&l) {
            *o = x[0];
        }
        for (o, x) in v[at + stride..at + stride + N].iter_mut().zip(&l) {
            *o = x[1];
        }
    }
}

/// `A`'s `K` columns of `D` entries (column-major `D × K` from `at`; the second lane's
/// block `stride` further on).
#[inline(always)]
pub(crate) fn load_cols<L: Lane, const D: usize, const K: usize>(
    v: &[f64],
    at: usize,
    stride: usize,
) -> [[L; D]; K] {
    std::array::from_fn(|c| L::load(v, at + c * D, stride))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Loads and stores move each lane's chunk, and `F2`'s operations are `f64`'s per lane.
    #[test]
    fn lanes_are_two_contacts() {
        let v: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let x: [F2; 3] = F2::load(&v, 1, 5);
        assert_eq!(x.map(F2::lanes), [[1.0, 6.0], [2.0, 7.0], [3.0, 8.0]]);
        let mut w = vec![0.0; 10];
        F2::store(&x, &mut w, 1, 5);
        assert_eq!(w, [0.0, 1.0, 2.0, 3.0, 0.0, 0.0, 6.0, 7.0, 8.0, 0.0]);
        let (a, b) = (F2::new(0.1, -3.0), F2::new(0.7, 1e-300));
        for (got, want) in [
            ((a + b).lanes(), [0.1 + 0.7, -3.0 + 1e-300]),
            ((a - b).lanes(), [0.1 - 0.7, -3.0 - 1e-300]),
            ((a * b).lanes(), [0.1 * 0.7, -3.0 * 1e-300]),
            ((a / b).lanes(), [0.1 / 0.7, -3.0 / 1e-300]),
        ] {
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        }
    }

    /// `lt_min(a, b)` is `sel_lt(a, b, a, b)` and `gt_max(a, b)` is `sel_gt(a, b, a, b)` for
    /// every pair of special values, NaN and signed zeros included.
    #[test]
    fn lt_min_and_gt_max_are_the_selections() {
        let v = [
            0.0,
            -0.0,
            1.5,
            -2.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::from_bits(1),
        ];
        for &x in &v {
            for &y in &v {
                let (a, b) = (F2::new(x, y), F2::new(y, x));
                let got = F2::lt_min(a, b).lanes();
                let want = F2::sel_lt(a, b, a, b).lanes();
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{x} {y}");
                let got = F2::gt_max(a, b).lanes();
                let want = F2::sel_gt(a, b, a, b).lanes();
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "max {x} {y}");
            }
        }
    }
}
