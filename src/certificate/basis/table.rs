//! What the code needs to know about a basis `z`, in one derived [`Table`] per basis: its
//! length, which `∂z_k/∂e_a` and `∂²z_k/∂e_a∂e_b` are not identically zero and how each is
//! formed, the indices of `e1, e2, e3`, the polynomial degrees, and the shift table `T(c)`
//! with `z(c + d) = T(c) z(d)`; and [`Derivs`], what the one evaluation of `z`, `J_z`, `∇²z`
//! (`Basis::derivs`) hands to the generic code and the verifier's cell evaluation.
//!
//! A polynomial basis is a list of monomial exponents ([`super::monomial`]) from which the
//! table is built at compile time, and evaluated from it; the trig basis keeps its closed
//! form ([`super::trig`]) and a hand-written table of the same shape.

use crate::interval::Scalar;

/// Largest basis dimension (the sextic's).
pub(crate) const NMAX: usize = 20;
/// Most structurally nonzero Hessian entries `(k, a ≤ b)` of a basis (the sextic's).
pub(crate) const HMAX: usize = 24;
/// Most entries of a shift table (the sextic's: 84, the 111 products of the expansion of
/// its monomials with the equal ones merged).
pub(crate) const SHIFT_MAX: usize = 128;

/// A nonzero derivative of a monomial, `mult · z_src` (`src = None`: the constant `mult`):
/// `∂(e1^a1 e2^a2 e3^a3)/∂e_x = a_x · (the monomial with one `e_x` less)`, which is itself
/// an entry of `z` (or 1), so its value is read off `z` at the cost of at most one product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Factor {
    /// The entry of `z` the derivative is a multiple of (`None`: of 1).
    pub(crate) src: Option<usize>,
    /// The multiplicity (`1 ≤ mult ≤ 6`, exact in f64). A multiple `mult · z_src` with
    /// `mult ≠ 1` costs one product (exact in f64, one outward rounding in intervals); with
    /// `mult = 1` it is `z_src` itself.
    pub(crate) mult: f64,
}

impl Factor {
    pub(crate) const NONE: Factor = Factor {
        src: None,
        mult: 0.0,
    };

    /// The derivative's value from the entries `z` of the basis.
    #[inline]
    pub(crate) fn value<T: Scalar>(&self, z: &[T]) -> T {
        match self.src {
            None => T::from_f64(self.mult),
            Some(j) if self.mult != 1.0 => z[j].mul_f64(self.mult),
            Some(j) => z[j],
        }
    }
}

/// How entry `k` of a polynomial `z` is formed: 1, a coordinate, or an earlier entry (the
/// monomial without its factor of largest index) times a coordinate. So `e1 e2 e3` is
/// `(e1 e2) e3`, the left-to-right product over the factors in increasing index order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ZForm {
    /// `z_k = 1`.
    One,
    /// `z_k = e_a`.
    Var(usize),
    /// `z_k = z_p · e_a`.
    Times(usize, usize),
}

/// A structurally nonzero second derivative `∂²z_k/∂e_a∂e_b` (`a ≤ b`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HessEntry {
    /// The entry of `z`.
    pub(crate) k: usize,
    /// The first coordinate (`a ≤ b`).
    pub(crate) a: usize,
    /// The second coordinate.
    pub(crate) b: usize,
    /// Its value (polynomial bases; unused for trig, whose closed form writes it).
    pub(crate) f: Factor,
}

impl HessEntry {
    pub(crate) const NONE: HessEntry = HessEntry {
        k: 0,
        a: 0,
        b: 0,
        f: Factor::NONE,
    };
}

/// One structurally nonzero entry `T_kj(c) = mult · Π_f c_f` of the shift matrix of a basis
/// closed under shifts: `z_k(c + d) = Σ_j T_kj(c) z_j(d)`, `z_j` a divisor of the monomial
/// `z_k`, `mult` the product of the binomial coefficients of the expansion of `(c + d)^k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ShiftEntry {
    /// Row: the monomial `z_k`.
    pub(crate) k: usize,
    /// Column: the divisor `z_j`.
    pub(crate) j: usize,
    /// How many ways the divisor arises (`e1² = (c1 + d1)²` has `2 c1 d1`: 2).
    pub(crate) mult: f64,
    /// Indices of the factors of `c` (increasing; `nf` used).
    pub(crate) f: [usize; 3],
    /// Number of factors of `c`.
    pub(crate) nf: usize,
}

impl ShiftEntry {
    pub(crate) const NONE: ShiftEntry = ShiftEntry {
        k: 0,
        j: 0,
        mult: 0.0,
        f: [0; 3],
        nf: 0,
    };
}

/// The two forms a basis comes in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Form {
    /// Monomials `e1^a1 e2^a2 e3^a3`, their exponents `[a1, a2, a3]` in the order of `z`.
    Monomials(&'static [[u8; 3]]),
    /// `(1, e1, e2, sin e3, 1 − cos e3, e2 sin e3, e1 sin e3)` ([`super::trig`]).
    Trig,
}

/// Everything the code needs of a basis besides its values, derived once (module docs).
/// Fixed-size arrays with lengths, so that a table is a compile-time constant.
#[derive(Debug)]
pub(crate) struct Table {
    pub(crate) form: Form,
    /// Length of `z`.
    pub(crate) n: usize,
    /// How each entry of a polynomial `z` is formed (unused for trig).
    pub(crate) zform: [ZForm; NMAX],
    /// `nz[a][..nz_len[a]]`: the `k` with `∂z_k/∂e_a ≢ 0`, increasing.
    pub(crate) nz: [[usize; NMAX]; 3],
    pub(crate) nz_len: [usize; 3],
    /// `jac[a][t]` = `∂z_k/∂e_a` for `k = nz[a][t]` (polynomial bases).
    pub(crate) jac: [[Factor; NMAX]; 3],
    /// The structurally nonzero `∂²z_k/∂e_a∂e_b`, `a ≤ b`, ordered by `k`, then `(a, b)`.
    pub(crate) hess: [HessEntry; HMAX],
    pub(crate) hess_len: usize,
    /// The shift table, ordered by `k`, then `j` (empty: not closed under shifts).
    pub(crate) shift: [ShiftEntry; SHIFT_MAX],
    pub(crate) shift_len: usize,
    /// The indices `i` with `z_i = e_1, e_2, e_3` (`sin e3` for trig).
    pub(crate) lin: [usize; 3],
    /// Whether `z` holds `e1, e2, e3` themselves.
    pub(crate) e_linear: bool,
}

/// `z`, `J_z` (row `k`: `∂z_k/∂e`; entries outside the table's `nz` are 0) and the values of
/// the table's Hessian entries (`hz[t]` for `hess[t]`), in fixed-size arrays.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Derivs<T> {
    pub(crate) z: [T; NMAX],
    pub(crate) j: [[T; 3]; NMAX],
    pub(crate) hz: [T; HMAX],
}

impl Table {
    /// `nz[a]` as a slice.
    #[inline]
    pub(crate) fn nz(&self, a: usize) -> &[usize] {
        &self.nz[a][..self.nz_len[a]]
    }

    /// The structurally nonzero second derivatives.
    #[inline]
    pub(crate) fn hess(&self) -> &[HessEntry] {
        &self.hess[..self.hess_len]
    }

    /// The shift table (empty when the basis is not closed under shifts).
    #[inline]
    pub(crate) fn shift(&self) -> &[ShiftEntry] {
        &self.shift[..self.shift_len]
    }

    /// Whether `∂z_k/∂e_a ≢ 0`.
    #[cfg(test)]
    pub(crate) fn depends(&self, k: usize, a: usize) -> bool {
        self.nz(a).contains(&k)
    }

    /// The exponents of a polynomial basis (`None` for trig).
    pub(crate) fn exponents(&self) -> Option<&'static [[u8; 3]]> {
        match self.form {
            Form::Monomials(m) => Some(m),
            Form::Trig => None,
        }
    }
}

impl<T: Scalar> Derivs<T> {
    /// All entries 0.
    #[inline(always)]
    pub(crate) fn zeros() -> Self {
        let zero = T::from_f64(0.0);
        Derivs {
            z: [zero; NMAX],
            j: [[zero; 3]; NMAX],
            hz: [zero; HMAX],
        }
    }
}
