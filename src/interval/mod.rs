//! Outward-rounded f64 interval arithmetic, enclosures of sin and cos that hold whatever
//! libm returns, and forward-mode dual numbers (`docs/math.md §9`).
//!
//! # Intervals
//!
//! An [`Interval`] `[lo, hi]` stands for every real number `x` with `lo ≤ x ≤ hi`. Each
//! operation `∘ ∈ {+, −, ×, ÷, sqrt}` computes its end points in f64 and then widens them by
//! one ulp (`f64::next_down` / `f64::next_up`). IEEE 754 makes every such f64 operation
//! *correctly rounded*: the computed end point is within half an ulp of the exact real result
//! of the same operation on the (exactly representable) operand end points, so after the
//! one-ulp widening the interval contains the exact real range. Inclusion is preserved by
//! composition, so any expression evaluated in [`Interval`]s encloses the exact real value of
//! the expression for every real point of its argument boxes (the *fundamental theorem of
//! interval arithmetic*). A NaN end point (e.g. `0 × ∞`) gives the whole line [`Interval::ENTIRE`];
//! division by an interval that contains 0 does too.
//!
//! # sin and cos without trusting libm
//!
//! For a point `x` (|x| ≤ 10⁸) we reduce by `k = round(x/(π/2))`: the remainder
//! `r = x − k·π/2` is enclosed as `(x − k·C1) − k·[C2_LO, C2_HI]` (Cody–Waite), where `C1` is
//! π/2 truncated to 30 bits (so `k·C1` is exact, and `x − k·C1` is exact by Sterbenz's lemma
//! in the usual case) and `[C2_LO, C2_HI]` encloses `π/2 − C1` (both checked against a
//! 30-digit rational enclosure of π in the tests), so `|r| ≤ π/4 + tiny`. Elsewhere π is
//! enclosed by `PI_LO = 3.141592653589793115…` < π < `PI_HI = next_up(PI_LO)`. Then `sin r` and
//! `cos r` are the Taylor polynomials of degree 17 and 16, evaluated in interval arithmetic
//! with interval coefficients `±1/n!` (themselves computed by outward-rounded division), plus
//! the Lagrange remainder `[−1, 1]·|r|ⁿ/n!` (`n` = 19 resp. 18; every derivative of sin and
//! cos is bounded by 1 in modulus; at `|r| ≤ π/4 + tiny` the remainders are below `10⁻¹⁹` and
//! `3·10⁻¹⁸`, under half an ulp of the values). The quadrant `k mod 4` maps `(sin r, cos r)` to
//! `(sin x, cos x)` exactly (`sin(r + π/2) = cos r`, …). Nothing comes from libm.
//!
//! For an interval `X = [a, b]`: sin attains its extremes over `X` at `a`, `b` or at an
//! interior critical point `π/2 + jπ` (value `+1` for even `j`, `−1` for odd `j`). The set of
//! candidate `j` is enclosed by the interval `(X − π/2)/π` computed in interval arithmetic
//! (which may include a `j` whose critical point lies just outside `X`: that only widens). So
//! `sin(X) ⊆ hull(sin a, sin b, ±1 for the candidate j)`, with the point enclosures above
//! for `sin a`, `sin b`. cos is the same with critical points `jπ`. A width above `2π` (or a
//! non-finite end) gives `[−1, 1]`.
//!
//! # Scalars and duals
//!
//! [`Scalar`] is the ring-with-sin/cos interface the basis, the dynamics and V are written
//! against, once: `f64` (for sampling and the search), [`Interval`] (for proofs) and
//! [`Dual<T>`] — forward-mode derivatives in 3 directions, `Dual { v, d }` meaning
//! `v + Σ dᵢ εᵢ` with `εᵢ εⱼ = 0`. Nesting `Dual<Dual<T>>` gives second derivatives.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `π` rounded down to f64: `3.141592653589793115997963…` (below π = 3.14159265358979323846…).
pub const PI_LO: f64 = std::f64::consts::PI;
/// The f64 right above [`PI_LO`], an upper bound of π.
pub const PI_HI: f64 = 3.141_592_653_589_793_6;

/// A closed interval `[lo, hi]` of reals with f64 ends, `lo ≤ hi` (ends may be infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The least f64 above `x` (`f64::next_up` without its data-dependent branches: interval end
/// points have random signs, and the branches of the library version were mispredicted on
/// about half of all calls). `x + 0.0` turns `−0` into `+0`; then the successor of a finite
/// `x ≥ 0` has the bit pattern `bits + 1`, of `x < 0` `bits − 1` (this also maps `−∞` to
/// `−f64::MAX`); `+∞` stays, and a NaN stays a NaN. A test compares it with `f64::next_up`.
#[inline]
fn up(x: f64) -> f64 {
    let y = x + 0.0;
    let b = y.to_bits() as i64;
    let next = f64::from_bits(b.wrapping_add(1 + 2 * (b >> 63)) as u64);
    if y == f64::INFINITY {
        y
    } else {
        next
    }
}

/// The greatest f64 below `x`: `−up(−x)` (see [`up`]).
#[inline]
fn down(x: f64) -> f64 {
    -up(-x)
}

impl Interval {
    /// The whole real line `[−∞, ∞]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `[lo, hi]`. Panics (debug and release) if `lo > hi` or either is NaN.
    pub fn new(lo: f64, hi: f64) -> Interval {
        assert!(lo <= hi, "Interval::new({lo}, {hi}): lo must be ≤ hi");
        Interval { lo, hi }
    }

    /// The degenerate interval `[x, x]` (exact: every f64 is a real number).
    #[inline]
    pub fn point(x: f64) -> Interval {
        Interval { lo: x, hi: x }
    }

    /// `[−r, r]` for `r ≥ 0`.
    pub fn symmetric(r: f64) -> Interval {
        Interval::new(-r, r)
    }

    /// An interval from computed (unwidened) ends: NaN gives [`Interval::ENTIRE`].
    #[inline]
    fn widen(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() {
            Interval::ENTIRE
        } else {
            Interval {
                lo: down(lo),
                hi: up(hi),
            }
        }
    }

    /// Width `hi − lo`, rounded up (an upper bound of the exact width).
    pub fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }

    /// Midpoint (an f64 inside the interval; not necessarily the exact midpoint).
    pub fn mid(&self) -> f64 {
        if self.lo == self.hi {
            return self.lo;
        }
        let m = 0.5 * self.lo + 0.5 * self.hi;
        m.clamp(self.lo, self.hi)
    }

    /// Half the width rounded up, `r` such that `self ⊆ [mid − r, mid + r]`.
    pub fn radius(&self) -> f64 {
        let m = self.mid();
        up((self.hi - m).max(m - self.lo))
    }

    /// `max |x|` over the interval (the magnitude).
    pub fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// `min |x|` over the interval (the mignitude).
    pub fn mig(&self) -> f64 {
        if self.lo > 0.0 {
            self.lo
        } else if self.hi < 0.0 {
            -self.hi
        } else {
            0.0
        }
    }

    /// Whether the real `x` lies in the interval.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `other ⊆ self`.
    pub fn contains_interval(&self, other: &Interval) -> bool {
        self.lo <= other.lo && other.hi <= self.hi
    }

    /// The smallest interval containing both.
    pub fn hull(&self, other: &Interval) -> Interval {
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// The intersection, or `None` if it is empty.
    pub fn intersect(&self, other: &Interval) -> Option<Interval> {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        (lo <= hi).then_some(Interval { lo, hi })
    }

    /// The intersection of two enclosures of the same quantity. They always overlap in exact
    /// arithmetic; if they do not (which can only happen through a bug), `self` is kept.
    pub fn meet(&self, other: &Interval) -> Interval {
        self.intersect(other).unwrap_or(*self)
    }

    /// `{x² : x ∈ self}` (tighter than `self * self`, which ignores the dependency).
    pub fn sqr(&self) -> Interval {
        let m = self.mag();
        let n = self.mig();
        let hi = up(m * m);
        let lo = if n == 0.0 { 0.0 } else { down(n * n).max(0.0) };
        if hi.is_nan() {
            return Interval::new(0.0, f64::INFINITY);
        }
        Interval { lo, hi }
    }

    /// `{|x| : x ∈ self}`.
    pub fn abs(&self) -> Interval {
        Interval {
            lo: self.mig(),
            hi: self.mag(),
        }
    }

    /// `{√x : x ∈ self, x ≥ 0}`; an interval entirely below 0 gives [`Interval::ENTIRE`].
    pub fn sqrt(&self) -> Interval {
        if self.hi < 0.0 || self.hi.is_nan() {
            return Interval::ENTIRE;
        }
        let lo = if self.lo <= 0.0 {
            0.0
        } else {
            down(self.lo.sqrt()).max(0.0)
        };
        Interval {
            lo,
            hi: up(self.hi.sqrt()),
        }
    }

    /// Enclosure of `{sin x : x ∈ self}` (see the module doc).
    pub fn sin(&self) -> Interval {
        trig_range(self, false)
    }

    /// Enclosure of `{cos x : x ∈ self}` (see the module doc).
    pub fn cos(&self) -> Interval {
        trig_range(self, true)
    }

    /// `(sin(self), cos(self))`, sharing the end-point evaluations.
    pub fn sin_cos(&self) -> (Interval, Interval) {
        if self.lo == self.hi {
            return sin_cos_point(self.lo);
        }
        let ends = (sin_cos_point(self.lo), sin_cos_point(self.hi));
        (
            trig_range_with(self, false, &ends),
            trig_range_with(self, true, &ends),
        )
    }

    /// `{x·c : x ∈ self}` for the f64 constant `c` (two products instead of four).
    #[inline]
    pub fn mul_f64(&self, c: f64) -> Interval {
        let (a, b) = if c >= 0.0 {
            (self.lo * c, self.hi * c)
        } else {
            (self.hi * c, self.lo * c)
        };
        Interval::widen(a, b)
    }

    /// Enclosure of `{xⁿ : x ∈ self}` by repeated multiplication (`n ≥ 1`), using
    /// [`Interval::sqr`] for the even steps.
    pub fn powi(&self, n: u32) -> Interval {
        match n {
            0 => Interval::point(1.0),
            1 => *self,
            _ if n.is_multiple_of(2) => self.powi(n / 2).sqr(),
            _ => self.powi(n - 1) * *self,
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, o: Interval) -> Interval {
        Interval::widen(self.lo + o.lo, self.hi + o.hi)
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, o: Interval) -> Interval {
        Interval::widen(self.lo - o.hi, self.hi - o.lo)
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    #[inline]
    fn mul(self, o: Interval) -> Interval {
        let a = self.lo * o.lo;
        let b = self.lo * o.hi;
        let c = self.hi * o.lo;
        let d = self.hi * o.hi;
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Interval::ENTIRE;
        }
        Interval::widen(a.min(b).min(c.min(d)), a.max(b).max(c.max(d)))
    }
}

impl Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Interval::ENTIRE;
        }
        let a = self.lo / o.lo;
        let b = self.lo / o.hi;
        let c = self.hi / o.lo;
        let d = self.hi / o.hi;
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Interval::ENTIRE;
        }
        Interval::widen(a.min(b).min(c.min(d)), a.max(b).max(c.max(d)))
    }
}

/// The transpose of the row-major `n × n` matrix `p`.
fn transpose(n: usize, p: &[f64]) -> Vec<f64> {
    let mut t = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            t[k * n + i] = p[i * n + k];
        }
    }
    t
}

/// A point (f64) matrix prepared for products with interval vectors ([`PointMatrix::mul_cols_into`]):
/// its transpose and the transpose of `|P|`, so that the rows are summed side by side.
/// Optionally a matrix known only up to a radius ([`PointMatrix::with_radius`]): every matrix
/// in `P ± R` (entrywise) is then covered by the products.
#[derive(Debug, Clone)]
pub struct PointMatrix {
    n: usize,
    /// `t[k·n + i] = P_ik`.
    t: Vec<f64>,
    /// `abs_t[k·n + i] = |P_ik|`.
    abs_t: Vec<f64>,
    /// `rad_t[k·n + i] = R_ik ≥ 0`, or empty for a point matrix.
    rad_t: Vec<f64>,
}

/// Most rows or columns of a [`PointMatrix`].
pub const POINT_MATRIX_MAX: usize = 20;

impl PointMatrix {
    /// The row-major `n × n` matrix `p` (`n ≤ POINT_MATRIX_MAX`; panics otherwise).
    pub fn new(n: usize, p: &[f64]) -> PointMatrix {
        assert!(
            n <= POINT_MATRIX_MAX && p.len() == n * n,
            "PointMatrix::new: bad size"
        );
        let t = transpose(n, p);
        let abs_t = t.iter().map(|x| x.abs()).collect();
        PointMatrix {
            n,
            t,
            abs_t,
            rad_t: Vec::new(),
        }
    }

    /// The set of matrices `{M : |M_ik − P_ik| ≤ R_ik}` (`p`, `rad` row-major `n × n`, every
    /// `R_ik ≥ 0`; panics otherwise): the products of [`PointMatrix::mul_cols_into`] then
    /// enclose `M x` for every such `M` — the form of a matrix computed in f64 with a
    /// rigorous bound of its error.
    pub fn with_radius(n: usize, p: &[f64], rad: &[f64]) -> PointMatrix {
        let (pt, rt) = (transpose(n, p), transpose(n, rad));
        PointMatrix::with_radius_transposed(n, pt, rt)
    }

    /// [`PointMatrix::with_radius`] of `Mᵀ` and `Rᵀ` given `M`, `R` row-major (no copy: the
    /// storage is the transpose). For a matrix known to be symmetric, `M ± R` and
    /// `Mᵀ ± Rᵀ` hold it alike.
    pub fn with_radius_transposed(n: usize, p_t: Vec<f64>, rad_t: Vec<f64>) -> PointMatrix {
        assert!(
            n <= POINT_MATRIX_MAX
                && p_t.len() == n * n
                && rad_t.len() == n * n
                && rad_t.iter().all(|r| *r >= 0.0),
            "PointMatrix::with_radius: bad size or radius"
        );
        let abs_t = p_t.iter().map(|x| x.abs()).collect();
        PointMatrix {
            n,
            t: p_t,
            abs_t,
            rad_t,
        }
    }

    /// An enclosure of the entry `(i, k)` of every matrix of the set (`P_ik ± R_ik`,
    /// rounded outward; `P_ik` itself for a point matrix).
    pub fn entry(&self, i: usize, k: usize) -> Interval {
        let m = self.t[k * self.n + i];
        match self.rad_t.get(k * self.n + i) {
            Some(&r) => Interval {
                lo: down(m - r),
                hi: up(m + r),
            },
            None => Interval { lo: m, hi: m },
        }
    }

    /// The dimension `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// `out[i] ⊇ {Σ_{k ∈ cols} P_ik x_k : x_k ∈ xs[k]}` for `i < n` (`xs.len() ≥ n`, `out.len() ≥ n`):
    /// `P x` with the entries of `x` outside `cols` taken as 0 (a Jacobian column with
    /// structural zeros), in midpoint-radius form.
    ///
    /// With `m_k = mid(x_k)` and `r_k` its radius rounded up, the exact value lies in
    /// `Σ P_ik m_k ± Σ |P_ik| r_k`. The sums are formed in plain f64 (recursive summation over
    /// `k` in the order of `cols`, no reassociation and no FMA in Rust), and the rounding error
    /// of `s_i = fl(Σ P_ik m_k)` is bounded by the standard estimate
    /// `|s_i − Σ P_ik m_k| ≤ γ_n Σ |P_ik m_k| + n·η` (`γ_n = n u / (1 − n u)`, `u = 2⁻⁵³`,
    /// `η = 2⁻¹⁰⁷⁴` the underflow of each product; sums do not underflow). For `n ≤ 20`
    /// (indeed for `n ≤ 31`), `γ_n < 32 u = 2⁻⁴⁸`, so with `w_k ≥ r_k + 2⁻⁴⁸ |m_k|` (rounded up) the half-width needed is
    /// at most `B_i + nη`, `B_i = Σ |P_ik| w_k`; the computed `B̂_i = fl(Σ |P_ik| w_k)` (all
    /// terms ≥ 0) has `B_i ≤ (B̂_i + nη)/(1 − γ_n)`, so any `h_i ≥ (1 + 2⁻⁴⁷)(B̂_i + (2n + 1)η)`
    /// suffices: `out[i] = [s_i − h_i, s_i + h_i]` rounded outward. It is
    /// the end-point form's enclosure up to a few ulps at a fraction of its cost. A non-finite
    /// end, or an overflow, gives [`Interval::ENTIRE`]. Tested against exact rationals.
    ///
    /// With a radius `R` ([`PointMatrix::with_radius`]) the exact value for any `M ∈ P ± R`
    /// differs from the point matrix's by `Σ (M_ik − P_ik) x_k`, at most `Σ R_ik a_k` with
    /// `a_k ≥ |m_k| + r_k` (rounded up); these `n` further non-negative terms are summed
    /// into the same `B̂_i`, a sum of at most `2n ≤ 40` terms, whose `γ_{2n} < 2⁻⁴⁷` and
    /// `(2n)·η` underflow the same `1 + 2⁻⁴⁶` and a tail of `(4n + 2)η` cover.
    pub fn mul_cols_into(&self, cols: &[usize], xs: &[Interval], out: &mut [Interval]) {
        const ETA: f64 = f64::from_bits(1); // 2^-1074, the least subnormal
        const TWO_M48: f64 = 1.0 / 281_474_976_710_656.0; // 2^-48, exact
        const ONE_P46: f64 = 1.0 + 4.0 * TWO_M48; // 1 + 2^-46, exact
        let n = self.n;
        assert!(n <= POINT_MATRIX_MAX && xs.len() >= n && out.len() >= n && cols.len() <= n);
        let mut s = [0.0f64; POINT_MATRIX_MAX];
        let mut b = [0.0f64; POINT_MATRIX_MAX];
        for &k in cols {
            let x = xs[k];
            let m = x.mid();
            let r = up((x.hi - m).max(m - x.lo));
            let w = up(r + up(m.abs() * TWO_M48));
            let col = &self.t[k * n..(k + 1) * n];
            let acol = &self.abs_t[k * n..(k + 1) * n];
            // rows side by side (each row's sum still runs over k in order)
            for ((si, bi), (&c, &ac)) in s[..n]
                .iter_mut()
                .zip(b[..n].iter_mut())
                .zip(col.iter().zip(acol))
            {
                *si += c * m;
                *bi += ac * w;
            }
            if !self.rad_t.is_empty() {
                let a = up(m.abs() + r);
                for (bi, &rr) in b[..n].iter_mut().zip(&self.rad_t[k * n..(k + 1) * n]) {
                    *bi += rr * a;
                }
            }
        }
        // h_i = fl(fl(B̂_i + (2n + 2)η)·(1 + 2⁻⁴⁶)) ≥ (1 + 2⁻⁴⁷)(B̂_i + (2n + 1)η): two
        // roundings of relative size ≤ u = 2⁻⁵³ cost less than the extra 2⁻⁴⁷ of the factor,
        // and when a result is subnormal (absolute error ≤ η/2, sums exact) the extra η of
        // the tail covers it.
        // exact: a small multiple of 2^-1074 (twice the terms with a radius)
        let terms = if self.rad_t.is_empty() { 1 } else { 2 } * cols.len();
        let tail = ETA * (2 * terms + 2) as f64;
        for ((o, &si), &bi) in out[..n].iter_mut().zip(&s[..n]).zip(&b[..n]) {
            let h = (bi + tail) * ONE_P46;
            let (lo, hi) = (down(si - h), up(si + h));
            *o = if (hi - lo).is_finite() {
                Interval { lo, hi }
            } else {
                Interval::ENTIRE
            };
        }
    }

    /// `P x` ([`PointMatrix::mul_cols_into`] over every column), written to `out[..n]`.
    pub fn mul_into(&self, xs: &[Interval], out: &mut [Interval]) {
        const ALL: [usize; POINT_MATRIX_MAX] = {
            let mut a = [0usize; POINT_MATRIX_MAX];
            let mut i = 0;
            while i < POINT_MATRIX_MAX {
                a[i] = i;
                i += 1;
            }
            a
        };
        self.mul_cols_into(&ALL[..self.n], xs, out);
    }
}

/// Number of Taylor terms: sin to degree `2·TERMS − 1`, cos to degree `2·TERMS − 2`.
const TERMS: usize = 9;

/// Interval enclosures of `1/n!` for `n = 0 … 2·TERMS + 1` (`n!` is exact in f64 for
/// `n ≤ 22`, so each is one outward-rounded division).
fn inv_factorials() -> &'static [Interval; 2 * TERMS + 2] {
    static CELL: std::sync::OnceLock<[Interval; 2 * TERMS + 2]> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let mut out = [Interval::point(1.0); 2 * TERMS + 2];
        let mut fact = 1.0f64;
        for (n, slot) in out.iter_mut().enumerate().skip(2) {
            fact *= n as f64; // exact: n! < 2^53 · 2^(powers of two in n!) for n ≤ 22
            *slot = Interval::point(1.0) / Interval::point(fact);
        }
        out
    })
}

/// `C1`: π/2 truncated to 30 significant bits (so `k·C1` is exact for `|k| < 2^23`).
const HALF_PI_C1: f64 = 1.570_796_325_802_803;
/// `π/2 − C1` lies in `[C2_LO, C2_HI]` (two adjacent f64; checked in the tests against a
/// rational enclosure of π).
const HALF_PI_C2_LO: f64 = 9.920_935_796_805_404e-10;
/// See [`HALF_PI_C2_LO`].
const HALF_PI_C2_HI: f64 = 9.920_935_796_805_406e-10;

/// `(sin r, cos r)` for an interval `r` with `|r| ≲ 1` by Taylor polynomials with the
/// Lagrange remainder (module doc).
fn taylor_sin_cos(r: Interval) -> (Interval, Interval) {
    let inv = inv_factorials();
    let r2 = r.sqr();
    // sin r = r · Σ_{k<TERMS} (−1)^k r^{2k}/(2k+1)!  + R_s,  |R_s| ≤ |r|^{2T+1}/(2T+1)!
    // cos r =     Σ_{k<TERMS} (−1)^k r^{2k}/(2k)!    + R_c,  |R_c| ≤ |r|^{2T}/(2T)!
    let coef = |n: usize, k: usize| if k.is_multiple_of(2) { inv[n] } else { -inv[n] };
    let mut ps = coef(2 * TERMS - 1, TERMS - 1);
    let mut pc = coef(2 * TERMS - 2, TERMS - 1);
    for k in (0..TERMS - 1).rev() {
        ps = ps * r2 + coef(2 * k + 1, k);
        pc = pc * r2 + coef(2 * k, k);
    }
    let m = Interval::point(r.mag());
    let m_2t = m.powi(2 * TERMS as u32);
    let rem_s = (m_2t * m * inv[2 * TERMS + 1]).hi;
    let rem_c = (m_2t * inv[2 * TERMS]).hi;
    let s = r * ps + Interval::symmetric(rem_s);
    let c = pc + Interval::symmetric(rem_c);
    (s, c)
}

const UNIT: Interval = Interval { lo: -1.0, hi: 1.0 };

/// Sound enclosures of `(sin x, cos x)` at the f64 point `x`.
pub fn sin_cos_point(x: f64) -> (Interval, Interval) {
    if !x.is_finite() || x.abs() > 1e8 {
        return (UNIT, UNIT);
    }
    let k = (x / (PI_LO * 0.5)).round();
    // Cody–Waite: r = (x − k·C1) − k·C2 with k·C1 exact. When k·C1/2 ≤ x ≤ 2·k·C1 (always,
    // for k ≥ 1 and |x − k·C1| ≤ π/4 + tiny) Sterbenz's lemma makes x − k·C1 exact.
    let kc1 = k * HALF_PI_C1;
    let d = if k == 0.0 {
        Interval::point(x)
    } else if (kc1 > 0.0 && 0.5 * kc1 <= x && x <= 2.0 * kc1)
        || (kc1 < 0.0 && 2.0 * kc1 <= x && x <= 0.5 * kc1)
    {
        Interval::point(x - kc1)
    } else {
        Interval::point(x) - Interval::point(kc1)
    };
    let r = d - Interval::point(k) * Interval::new(HALF_PI_C2_LO, HALF_PI_C2_HI);
    let (s, c) = taylor_sin_cos(r);
    let (s, c) = match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (s.meet(&UNIT), c.meet(&UNIT))
}

/// Range enclosure of sin (`cos = false`) or cos (`cos = true`) over `x` (module doc).
fn trig_range(x: &Interval, cos: bool) -> Interval {
    if x.lo == x.hi {
        let (s, c) = sin_cos_point(x.lo);
        return if cos { c } else { s };
    }
    let ends = (sin_cos_point(x.lo), sin_cos_point(x.hi));
    trig_range_with(x, cos, &ends)
}

type SinCos = (Interval, Interval);

/// [`trig_range`] with the end-point enclosures given.
fn trig_range_with(x: &Interval, cos: bool, ends: &(SinCos, SinCos)) -> Interval {
    if !(x.lo.is_finite() && x.hi.is_finite())
        || x.hi - x.lo >= std::f64::consts::TAU
        || x.mag() > 1e8
    {
        return UNIT;
    }
    let pi = Interval::new(PI_LO, PI_HI);
    // Critical points: sin at π/2 + jπ, cos at jπ; +1 for even j, −1 for odd j.
    let shift = if cos {
        Interval::point(0.0)
    } else {
        Interval::new(PI_LO * 0.5, PI_HI * 0.5)
    };
    let js = (*x - shift) / pi;
    let (pa, pb) = ends;
    let (ea, eb) = if cos { (pa.1, pb.1) } else { (pa.0, pb.0) };
    let mut out = ea.hull(&eb);
    let (j0, j1) = (js.lo.ceil(), js.hi.floor());
    let mut j = j0;
    while j <= j1 {
        if (j as i64).rem_euclid(2) == 0 {
            out.hi = 1.0;
        } else {
            out.lo = -1.0;
        }
        j += 1.0;
    }
    out.meet(&UNIT)
}

/// The arithmetic the basis, the dynamics and V are written against once: a commutative
/// ring with constants and sin/cos (implemented by `f64`, [`Interval`] and [`Dual`]).
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// The constant `x`.
    fn from_f64(x: f64) -> Self;
    /// `sin` (for [`Interval`], a sound enclosure).
    fn sin(&self) -> Self;
    /// `cos` (for [`Interval`], a sound enclosure).
    fn cos(&self) -> Self;
    /// `(sin, cos)` together (one range analysis for [`Interval`]).
    fn sin_cos(&self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// `self × c` for the constant `c` (cheaper than `self * from_f64(c)` for intervals and
    /// duals; the same value, with the same soundness).
    fn mul_f64(self, c: f64) -> Self {
        self * Self::from_f64(c)
    }
}

impl Scalar for f64 {
    #[inline]
    fn from_f64(x: f64) -> f64 {
        x
    }
    #[inline]
    fn sin(&self) -> f64 {
        f64::sin(*self)
    }
    #[inline]
    fn cos(&self) -> f64 {
        f64::cos(*self)
    }
}

impl Scalar for Interval {
    #[inline]
    fn from_f64(x: f64) -> Interval {
        Interval::point(x)
    }
    fn sin(&self) -> Interval {
        Interval::sin(self)
    }
    fn cos(&self) -> Interval {
        Interval::cos(self)
    }
    fn sin_cos(&self) -> (Interval, Interval) {
        Interval::sin_cos(self)
    }
    #[inline]
    fn mul_f64(self, c: f64) -> Interval {
        Interval::mul_f64(&self, c)
    }
}

/// Forward-mode dual number in 3 directions: `v + Σᵢ d[i] εᵢ`, `εᵢ εⱼ = 0`. Evaluating an
/// expression on `Dual::variable(x, i)` inputs yields its value and gradient; nesting
/// (`Dual<Dual<T>>`) yields the Hessian (see [`Dual::variables2`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<T> {
    /// Value.
    pub v: T,
    /// Partial derivatives in the 3 directions.
    pub d: [T; 3],
}

impl<T: Scalar> Dual<T> {
    /// A constant (zero derivatives).
    pub fn constant(v: T) -> Self {
        let z = T::from_f64(0.0);
        Dual { v, d: [z; 3] }
    }
    /// The independent variable number `i` (0..3) with value `v`.
    pub fn variable(v: T, i: usize) -> Self {
        let mut x = Self::constant(v);
        x.d[i] = T::from_f64(1.0);
        x
    }
    /// The three independent variables `(x0, x1, x2)` seeded with unit derivatives.
    pub fn variables(x: &[T; 3]) -> [Self; 3] {
        [
            Self::variable(x[0], 0),
            Self::variable(x[1], 1),
            Self::variable(x[2], 2),
        ]
    }
}

impl<T: Scalar> Dual<Dual<T>> {
    /// The three variables seeded for second derivatives: for a result `r`, `r.v.v` is the
    /// value, `r.v.d[k]` (= `r.d[k].v`) the k-th partial, `r.d[j].d[k]` the (j, k) second
    /// partial.
    pub fn variables2(x: &[T; 3]) -> [Self; 3] {
        let inner = Dual::variables(x);
        let one = Dual::constant(T::from_f64(1.0));
        let zero = Dual::constant(T::from_f64(0.0));
        let mut out = [Dual::constant(inner[0]); 3];
        for i in 0..3 {
            let mut d = [zero; 3];
            d[i] = one;
            out[i] = Dual { v: inner[i], d };
        }
        out
    }
}

impl<T: Scalar> Add for Dual<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v + o.v,
            d: [self.d[0] + o.d[0], self.d[1] + o.d[1], self.d[2] + o.d[2]],
        }
    }
}

impl<T: Scalar> Sub for Dual<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v - o.v,
            d: [self.d[0] - o.d[0], self.d[1] - o.d[1], self.d[2] - o.d[2]],
        }
    }
}

impl<T: Scalar> Neg for Dual<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual {
            v: -self.v,
            d: [-self.d[0], -self.d[1], -self.d[2]],
        }
    }
}

impl<T: Scalar> Mul for Dual<T> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v * o.v,
            d: [
                self.d[0] * o.v + self.v * o.d[0],
                self.d[1] * o.v + self.v * o.d[1],
                self.d[2] * o.v + self.v * o.d[2],
            ],
        }
    }
}

impl<T: Scalar> Scalar for Dual<T> {
    fn from_f64(x: f64) -> Self {
        Dual::constant(T::from_f64(x))
    }
    fn sin(&self) -> Self {
        let c = self.v.cos();
        Dual {
            v: self.v.sin(),
            d: [self.d[0] * c, self.d[1] * c, self.d[2] * c],
        }
    }
    fn cos(&self) -> Self {
        let s = -self.v.sin();
        Dual {
            v: self.v.cos(),
            d: [self.d[0] * s, self.d[1] * s, self.d[2] * s],
        }
    }
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        let ms = -s;
        (
            Dual {
                v: s,
                d: [self.d[0] * c, self.d[1] * c, self.d[2] * c],
            },
            Dual {
                v: c,
                d: [self.d[0] * ms, self.d[1] * ms, self.d[2] * ms],
            },
        )
    }
    #[inline]
    fn mul_f64(self, c: f64) -> Self {
        Dual {
            v: self.v.mul_f64(c),
            d: [
                self.d[0].mul_f64(c),
                self.d[1].mul_f64(c),
                self.d[2].mul_f64(c),
            ],
        }
    }
}

#[cfg(test)]
mod tests;
