//! Allocation-free interval evaluation of `V`, `∇V`, `∇²V`, `F` and `∂F/∂e` on a cell, the
//! per-cell work of the branch and bound (`docs/math.md §9`).
//!
//! The same formulas as [`super::super::basis`] (`∇V = 2 J_zᵀ P z`,
//! `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`), with three changes that only make them cheaper:
//!
//! * `z`, `J_z` and `∇²z` come from the basis's [`Table`] ([`Table::derivs`], into fixed-size
//!   arrays), whose structural zeros (`Table::nz`, `Table::hess`) are skipped;
//! * the products of the point matrix `P` with interval vectors (`P z` and the columns
//!   `P ∂z/∂e_a`) are midpoint-radius sums ([`PointMatrix::mul_cols_into`]), as tight as the end-point
//!   form up to a few ulps and a fraction of its cost;
//! * `∂F/∂e` is written by hand (the derivative of [`error_rhs_with_trig`] term by term)
//!   instead of forward-mode duals, which spend most of their work on products with 0 and 1.
//!
//! Every quantity is an outward-rounded enclosure of the exact real one for every point of the
//! cell; the tests compare each with the generic dual-number code and with point values.

#![allow(clippy::needless_range_loop)] // index loops read like the sums

use super::super::basis::{error_rhs_with_trig, Basis, Derivs, Table, NMAX, SHIFT_MAX};
use crate::interval::{Interval, PointMatrix};
use crate::model::{Gains, Theta};

const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
#[cfg(test)]
const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };
const TWO: Interval = Interval { lo: 2.0, hi: 2.0 };

/// `V`, `∇V` (and `∇²V`) of one candidate on interval boxes, without allocation.
pub(super) struct VEval {
    basis: Basis,
    table: &'static Table,
    p: PointMatrix,
    /// `P` row-major (empty for a shifted evaluator: no second shift).
    p_rows: Vec<f64>,
}

/// `2⁻⁴⁶`, the relative error bound of [`VEval::shifted`]'s `Q`.
const TWO_M46: f64 = 1.0 / 70_368_744_177_664.0;
/// `2⁻⁷⁰⁰` (biased exponent `1023 − 700`): covers every underflow in [`VEval::shifted`]'s `Q`.
const TINY: f64 = f64::from_bits(323u64 << 52);
/// Largest `|c_a|` for which [`VEval::shifted`] is used (no overflow of `T`, `Q`).
const SHIFT_MAX_C: f64 = 1.0e3;
/// Smaller `|c_a|` are taken as 0 by [`VEval::shifted`] (no underflow in `T`).
const SHIFT_MIN_C: f64 = 1.0e-90;

impl VEval {
    /// For a shifted evaluator ([`VEval::shifted`]), `V` and `∇V` at its centre `c'`
    /// (`d = 0`): `z(0) = (1, 0, …)`, so `V(c') = Q_00` and `∇V(c')_a = 2 Q_{ℓ_a 0}` with
    /// `ℓ_a` the index of `e_a` ([`Basis::linear_indices`]), read off `Q̂ ± R`.
    pub(super) fn centre_values(&self) -> (Interval, [Interval; 3]) {
        let lin = self.table.lin;
        (self.p.entry(0, 0), lin.map(|l| TWO * self.p.entry(l, 0)))
    }

    /// The evaluator of `V = z(e)ᵀ P z(e)` (`p` row-major, `dim × dim`).
    pub(super) fn new(basis: Basis, p: &[f64]) -> Self {
        let table = basis.table();
        VEval {
            basis,
            table,
            p: PointMatrix::new(table.n, p),
            p_rows: p.to_vec(),
        }
    }

    /// The **shifted** evaluator about a point near `c`: with `c'` = `c` with components below
    /// [`SHIFT_MIN_C`] in magnitude set to 0, returns `(c', W)` where `W` evaluates
    /// `d ↦ V(c' + d) = z(d)ᵀ Q z(d)`, `Q = T(c')ᵀ P T(c')` (`z(c' + d) = T(c') z(d)`,
    /// the basis's [`Table::shift`]). On a cell `X`, `W` at `D = X − c'` (a box about 0)
    /// encloses `V`, `∇V`, `∇²V` on `X` (the derivatives in `d` and `e` agree) with far less
    /// overestimation than `self` at `X`: the cancellations between the entries of `P`
    /// happen once, in `Q`, instead of between interval terms that each carry the cell's
    /// width. `None` without a shift table (trig, quadratic) or with `|c_a| > `
    /// [`SHIFT_MAX_C`] or non-finite values.
    ///
    /// `Q` is formed in f64 as `Q̂ = fl(T̂ᵀ fl(P T̂))` with a rigorous radius: `T̂_kj` is a
    /// product of at most three f64 (two roundings; `mult ∈ {2, 3}` one more at most), so
    /// `T = T̂ + E`, `|E| ≤ ε|T̂|`, `ε = γ₃/(1 − γ₃)`; the two products are sums of at most
    /// `n ≤ 20` terms each, `|Q̂ − T̂ᵀPT̂| ≤ γ_n (2 + γ_n) A`, `A = |T̂|ᵀ|P||T̂|`, and
    /// `|TᵀPT − T̂ᵀPT̂| ≤ (2ε + ε²) A`. With `γ₂₀ < 2.23·10⁻¹⁵` the sum is below
    /// `5.2·10⁻¹⁵ A < 2⁻⁴⁷ A`; `A` itself is computed as `Â` (non-negative terms, so
    /// `A ≤ Â (1 + γ_n)² + …`), and `R = fl(Â·2⁻⁴⁶) + 2⁻⁷⁰⁰` (rounded up) covers it with a
    /// factor 2 to spare. Underflow: `|c'_a| ∈ {0} ∪ [10⁻⁹⁰, 10³]`, so the products in `T̂`
    /// do not underflow; each product in `P T̂` and `T̂ᵀ(·)` errs by at most `2⁻¹⁰⁷⁴` more,
    /// at most `n (n·3·10⁹ + 1)·2⁻¹⁰⁷⁴ < 2⁻⁷⁰⁰` in all. `Q` is then any matrix in
    /// `Q̂ ± R` ([`PointMatrix::with_radius`]).
    pub(super) fn shifted(&self, c: &[f64; 3]) -> Option<([f64; 3], VEval)> {
        let shift = self.table.shift();
        if shift.is_empty()
            || self.p_rows.is_empty()
            || c.iter().any(|x| x.is_nan() || x.abs() > SHIFT_MAX_C)
        {
            return None;
        }
        let c = c.map(|x| if x.abs() < SHIFT_MIN_C { 0.0 } else { x });
        let n = self.table.n;
        let p = &self.p_rows;
        // T̂ entries
        let mut tv = [0.0f64; SHIFT_MAX];
        for (t, e) in tv.iter_mut().zip(shift) {
            let mut v = 1.0;
            for &a in &e.f[..e.nf] {
                v *= c[a];
            }
            *t = e.mult * v;
        }
        let tv = &tv[..shift.len()];
        // Y = P T̂, Yabs = |P||T̂| (column j of Y from the entries (k, j))
        let mut y = [0.0f64; NMAX * NMAX];
        let mut ya = [0.0f64; NMAX * NMAX];
        for (e, &t) in shift.iter().zip(tv) {
            let ta = t.abs();
            for i in 0..n {
                let pik = p[i * n + e.k];
                y[i * n + e.j] += pik * t;
                ya[i * n + e.j] += pik.abs() * ta;
            }
        }
        // Q = T̂ᵀ Y, A = |T̂|ᵀ Yabs (row j of Q from the entries (k, j): Q_jm += T_kj Y_km),
        // the upper triangle m ≥ j only, then mirrored: Q is symmetric, so an enclosure of
        // Q_jm is one of Q_mj
        let mut q = vec![0.0f64; n * n];
        let mut a = vec![0.0f64; n * n];
        for (e, &t) in shift.iter().zip(tv) {
            let ta = t.abs();
            let (qr, ar) = (
                &mut q[e.j * n + e.j..(e.j + 1) * n],
                &mut a[e.j * n + e.j..(e.j + 1) * n],
            );
            let (yr, yar) = (
                &y[e.k * n + e.j..(e.k + 1) * n],
                &ya[e.k * n + e.j..(e.k + 1) * n],
            );
            for m in 0..qr.len() {
                qr[m] += t * yr[m];
                ar[m] += ta * yar[m];
            }
        }
        for j in 0..n {
            for m in 0..j {
                q[j * n + m] = q[m * n + j];
                a[j * n + m] = a[m * n + j];
            }
        }
        for r in a.iter_mut() {
            *r = (*r * TWO_M46 + TINY).next_up();
        }
        if !q.iter().chain(&a).all(|x| x.is_finite()) {
            return None;
        }
        // Q is symmetric, so Q̂ᵀ ± Rᵀ holds it as well as Q̂ ± R: the row-major Q̂ is the
        // transposed storage of Q̂ᵀ (no copy).
        Some((
            c,
            VEval {
                basis: self.basis,
                table: self.table,
                p: PointMatrix::with_radius_transposed(n, q, a),
                p_rows: Vec::new(),
            },
        ))
    }

    /// `(V(e), ∇V(e))` enclosed over the box `e`; `sc` = `(sin e3, cos e3)` if known.
    pub(super) fn v_grad(
        &self,
        e: &[Interval; 3],
        sc: Option<(Interval, Interval)>,
    ) -> (Interval, [Interval; 3]) {
        let d = self.basis.derivs(e, sc);
        let n = self.table.n;
        let mut y = [ZERO; NMAX];
        self.p.mul_into(&d.z[..n], &mut y);
        (dot(&d.z[..n], &y[..n]), self.grad(&d, &y))
    }

    fn grad(&self, d: &Derivs<Interval>, y: &[Interval; NMAX]) -> [Interval; 3] {
        [0, 1, 2].map(|a| {
            let nz = self.table.nz(a);
            let mut acc = d.j[nz[0]][a] * y[nz[0]];
            for &k in &nz[1..] {
                acc = acc + d.j[k][a] * y[k];
            }
            TWO * acc
        })
    }

    /// `(V(e), ∇V(e), ∇²V(e))` enclosed over the box `e`; `sc` = `(sin e3, cos e3)` if known.
    #[cfg(test)]
    pub(super) fn v_grad_hess(
        &self,
        e: &[Interval; 3],
        sc: Option<(Interval, Interval)>,
    ) -> (Interval, [Interval; 3], [[Interval; 3]; 3]) {
        let (v, g, part) = self.v_grad_partial(e, sc);
        (v, g, self.hess(&part))
    }

    /// [`VEval::v_grad`] keeping what [`VEval::hess`] needs (so a pruned cell skips it).
    pub(super) fn v_grad_partial(
        &self,
        e: &[Interval; 3],
        sc: Option<(Interval, Interval)>,
    ) -> (Interval, [Interval; 3], Partial) {
        let d = self.basis.derivs(e, sc);
        let n = self.table.n;
        let mut y = [ZERO; NMAX];
        self.p.mul_into(&d.z[..n], &mut y);
        let g = self.grad(&d, &y);
        (dot(&d.z[..n], &y[..n]), g, Partial { d, y })
    }

    /// `∇²V` on the box of [`VEval::v_grad_partial`].
    pub(super) fn hess(&self, part: &Partial) -> [[Interval; 3]; 3] {
        let (d, y) = (&part.d, &part.y);
        // P c_b, c_b = (∂z_k/∂e_b)_k, over the nonzero entries of c_b
        let mut pc = [[ZERO; NMAX]; 3];
        for b in 0..3 {
            let mut col = [ZERO; NMAX];
            let nz = self.table.nz(b);
            for &k in nz {
                col[k] = d.j[k][b];
            }
            self.p.mul_cols_into(nz, &col, &mut pc[b]);
        }
        let mut h = [[ZERO; 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let nz = self.table.nz(a);
                let mut acc = d.j[nz[0]][a] * pc[b][nz[0]];
                for &i in &nz[1..] {
                    acc = acc + d.j[i][a] * pc[b][i];
                }
                for (t, h) in self.table.hess().iter().enumerate() {
                    if (h.a, h.b) == (a, b) {
                        acc = acc + y[h.k] * d.hz[t];
                    }
                }
                h[a][b] = TWO * acc;
                h[b][a] = h[a][b];
            }
        }
        h
    }
}

/// What [`VEval::hess`] needs from [`VEval::v_grad_partial`]: `z`, `J_z`, `∇²z` and `P z`.
pub(super) struct Partial {
    d: Derivs<Interval>,
    y: [Interval; NMAX],
}

fn dot(a: &[Interval], b: &[Interval]) -> Interval {
    let mut acc = a[0] * b[0];
    for k in 1..a.len() {
        acc = acc + a[k] * b[k];
    }
    acc
}

/// `F(θ, e)` ([`error_rhs_with_trig`], the one definition) and `jf[b][a] = ∂F_b/∂e_a`
/// enclosed over the box `e` (`s`, `c` enclose `sin e3`, `cos e3` there), with
/// `Ω = ω + k2 v e2 + k3 e3`:
///
/// ```text
/// ∂F1/∂e = (−k1,          Ω + k2 v e2,   k3 e2 − v sin e3)
/// ∂F2/∂e = (−(Ω + k1 σ),  −k2 v e1,      v cos e3 − k3 e1)
/// ∂F3/∂e = (0,            −k2 v,         −k3)
/// ```
///
/// Products of two f64 data (`k2 v`, `k1 σ`) are formed in intervals, as in
/// [`error_rhs_with_trig`].
pub(super) fn rhs_jacobian(
    gains: &Gains,
    th: &Theta,
    e: &[Interval; 3],
    s: Interval,
    c: Interval,
) -> ([Interval; 3], [[Interval; 3]; 3]) {
    let f = error_rhs_with_trig(gains, th, e, s, c);
    let [e1, e2, e3] = *e;
    let (v, sigma) = (th.v_ref, th.sigma);
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let k2v = Interval::point(k2).mul_f64(v);
    let om = Interval::point(th.omega_ref) + e2.mul_f64(k2).mul_f64(v) + e3.mul_f64(k3);
    let jf = [
        [
            Interval::point(-k1),
            om + e2 * k2v,
            e2.mul_f64(k3) - s.mul_f64(v),
        ],
        [
            -(om + Interval::point(k1).mul_f64(sigma)),
            -(e1 * k2v),
            c.mul_f64(v) - e1.mul_f64(k3),
        ],
        [ZERO, -k2v, Interval::point(-k3)],
    ];
    (f, jf)
}

#[cfg(test)]
mod tests {
    use super::super::super::basis::{error_rhs, v_gradient, v_hessian, ALL_BASES};
    use super::*;
    use crate::exact::tests::Rng;
    use crate::interval::Dual;

    fn random_p(rng: &mut Rng, n: usize) -> Vec<f64> {
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in i..n {
                let x = rng.uniform(-2.0, 2.0);
                p[i * n + j] = x;
                p[j * n + i] = x;
            }
        }
        p
    }

    fn close(a: &Interval, b: &Interval, what: &str) {
        close_with(a, b, what, 0.0)
    }

    /// [`close`], the tolerance at least `extra` (the sextic's sums of 20 terms up to
    /// `|P| |e|⁶` cancel to results far smaller than their terms, so the end-point and the
    /// midpoint-radius enclosures differ by more ulps of the result).
    fn close_with(a: &Interval, b: &Interval, what: &str, extra: f64) {
        // same enclosure up to rounding: the ends agree to ~1e-12 of the magnitude
        let tol = (1e-12 * (1.0 + a.mag().max(b.mag()))).max(extra);
        assert!(
            (a.lo - b.lo).abs() <= tol && (a.hi - b.hi).abs() <= tol,
            "{what}: {a:?} vs {b:?}"
        );
    }

    /// The evaluator gives the enclosures of the generic (dual-number, Vec) code up to
    /// rounding, and contains the f64 values at points of the box.
    #[test]
    fn cell_evaluation_matches_the_generic_code_and_contains_point_values() {
        let mut rng = Rng(31);
        for b in ALL_BASES {
            let p = random_p(&mut rng, b.dim());
            let ev = VEval::new(b, &p);
            for _ in 0..200 {
                let c = [
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-3.0, 3.0),
                ];
                let w = 10f64.powf(rng.uniform(-9.0, -1.0));
                let x = c.map(|m| Interval::new(m - w, m + w));
                let (v, g, h) = ev.v_grad_hess(&x, None);
                let (v2, g2) = ev.v_grad(&x, None);
                let (vo, go, ho) = v_hessian(b, &p, &x);
                // the sextic's terms: ~Σ|P| (1 + |e|)⁶, rounded at 2⁻⁵³ each
                let extra = if b == Basis::Sextic {
                    let mag = 1.0 + c.iter().fold(w, |m, x| m.max(x.abs() + w));
                    1e-15 * p.iter().map(|x| x.abs()).sum::<f64>() * mag.powi(6)
                } else {
                    0.0
                };
                close_with(&v, &vo, "V", extra);
                assert_eq!((v, g), (v2, g2));
                for a in 0..3 {
                    close_with(&g[a], &go[a], "grad", extra);
                    for k in 0..3 {
                        close_with(&h[a][k], &ho[a][k], "hess", extra);
                    }
                }
                // point values at the centre and at random points of the box
                for _ in 0..4 {
                    let e = [0, 1, 2].map(|a| c[a] + w * rng.uniform(-1.0, 1.0));
                    let (pv, pg, ph) = v_hessian(b, &p, &e);
                    assert!(v.contains(pv) || (v.mid() - pv).abs() < 1e-12, "{b:?} V");
                    for a in 0..3 {
                        assert!(g[a].lo <= pg[a] + 1e-12 && pg[a] - 1e-12 <= g[a].hi);
                        for k in 0..3 {
                            assert!(
                                h[a][k].lo <= ph[a][k] + 1e-11 && ph[a][k] - 1e-11 <= h[a][k].hi
                            );
                        }
                    }
                }
                // a point box: the generic gradient, too
                let cp = c.map(Interval::point);
                let (vp, gp) = ev.v_grad(&cp, None);
                let (vq, gq) = v_gradient(b, &p, &cp);
                close_with(&vp, &vq, "V(c)", extra);
                for a in 0..3 {
                    close_with(&gp[a], &gq[a], "grad(c)", extra);
                }
            }
        }
    }

    /// The shift table expands `z(c + d) = T(c) z(d)` for every polynomial basis closed
    /// under shifts (and only those have one), at random `c`, `d` (so every multiplicity,
    /// a product of binomial coefficients, is right).
    #[test]
    fn shift_tables_expand_z_of_a_shifted_point() {
        let mut rng = Rng(57);
        for b in ALL_BASES {
            let table = b.table().shift();
            assert_eq!(
                table.is_empty(),
                matches!(b, Basis::Quadratic | Basis::Trig)
            );
            assert!(table.len() <= SHIFT_MAX);
            // one entry per (k, j), ordered by k (the order of VEval::shifted's sums), each a
            // divisor z_j of z_k times c to the missing degree
            assert!(table
                .windows(2)
                .all(|w| (w[0].k, w[0].j) < (w[1].k, w[1].j)));
            if let Some(exps) = b.table().exponents() {
                for e in table {
                    let (mk, mj) = (exps[e.k], exps[e.j]);
                    let mut rest = [0u8; 3];
                    for &a in &e.f[..e.nf] {
                        rest[a] += 1;
                    }
                    assert_eq!([0, 1, 2].map(|a| mj[a] + rest[a]), mk, "{b:?} {e:?}");
                }
            }
            for _ in 0..200 {
                let c = [0, 1, 2].map(|_| rng.uniform(-2.0, 2.0));
                let d = [0, 1, 2].map(|_| rng.uniform(-2.0, 2.0));
                let zs: Vec<f64> = b.eval(&[c[0] + d[0], c[1] + d[1], c[2] + d[2]]);
                let zd: Vec<f64> = b.eval(&d);
                let mut tz = vec![0.0; b.dim()];
                for e in table {
                    let cf: f64 = e.f[..e.nf].iter().map(|&a| c[a]).product();
                    tz[e.k] += e.mult * cf * zd[e.j];
                }
                if !table.is_empty() {
                    for k in 0..b.dim() {
                        assert!(
                            (tz[k] - zs[k]).abs() < 1e-11,
                            "{b:?} z_{k}: {} vs {}",
                            tz[k],
                            zs[k]
                        );
                    }
                }
            }
        }
    }

    /// The shifted `Q̂ ± R` holds the exact `Q = T(c')ᵀ P T(c')` (rationals), read off as the
    /// products of the shifted matrix with the unit vectors; tiny centre components are set
    /// to 0 and huge ones refused.
    #[test]
    fn shifted_q_encloses_the_exact_q() {
        use crate::exact::q as qx;
        let mut rng = Rng(59);
        for b in [Basis::Lifted, Basis::Quartic, Basis::Sextic] {
            let n = b.dim();
            for trial in 0..40 {
                let p: Vec<f64> = random_p(&mut rng, n)
                    .iter()
                    .map(|x| x * 10f64.powi(trial % 7))
                    .collect();
                let ev = VEval::new(b, &p);
                let mut c = [0, 1, 2].map(|_| rng.uniform(-1.0, 1.0));
                if trial % 5 == 1 {
                    c[trial as usize % 3] = 1e-95;
                }
                if trial % 5 == 2 {
                    c[1] = 0.0;
                }
                let (cs, evq) = ev.shifted(&c).expect("a shifted evaluator");
                for a in 0..3 {
                    assert_eq!(cs[a], if c[a].abs() < SHIFT_MIN_C { 0.0 } else { c[a] });
                }
                // exact T(c') and Q
                let table = b.table().shift();
                let mut t = vec![qx(0.0).unwrap(); n * n];
                for e in table {
                    let mut v = qx(e.mult).unwrap();
                    for &a in &e.f[..e.nf] {
                        v *= qx(cs[a]).unwrap();
                    }
                    t[e.k * n + e.j] += v;
                }
                for j in 0..n {
                    let mut unit = [ZERO; NMAX];
                    unit[j] = ONE;
                    let mut col = [ZERO; NMAX];
                    evq.p.mul_into(&unit[..n], &mut col);
                    for i in 0..n {
                        // Q_ij = Σ_kl T_ki P_kl T_lj
                        let mut exact = qx(0.0).unwrap();
                        for k in 0..n {
                            for l in 0..n {
                                if t[k * n + i] != qx(0.0).unwrap()
                                    && t[l * n + j] != qx(0.0).unwrap()
                                {
                                    exact +=
                                        &t[k * n + i] * qx(p[k * n + l]).unwrap() * &t[l * n + j];
                                }
                            }
                        }
                        let (lo, hi) = (qx(col[i].lo).unwrap(), qx(col[i].hi).unwrap());
                        assert!(lo <= exact && exact <= hi, "{b:?} Q_{i}{j}: {:?}", col[i]);
                    }
                }
            }
            assert!(VEval::new(b, &random_p(&mut rng, n))
                .shifted(&[0.0, 2e3, 0.0])
                .is_none());
        }
        assert!(VEval::new(Basis::Trig, &random_p(&mut rng, 7))
            .shifted(&[0.1; 3])
            .is_none());
    }

    /// On small cells the shifted enclosures of `V`, `∇V`, `∇²V` contain the point values
    /// and are much narrower than the direct ones (the reason for the shift: a direct
    /// evaluation of a sextic with entries that cancel is several times too wide).
    #[test]
    fn shifted_enclosures_contain_point_values_and_are_tighter() {
        let mut rng = Rng(61);
        for b in [Basis::Lifted, Basis::Quartic, Basis::Sextic] {
            let n = b.dim();
            let p: Vec<f64> = random_p(&mut rng, n).iter().map(|x| 100.0 * x).collect();
            let ev = VEval::new(b, &p);
            let (mut ws, mut wd) = (0.0, 0.0);
            for _ in 0..200 {
                let c = [0, 1, 2].map(|_| rng.uniform(-0.6, 0.6));
                let w = 10f64.powf(rng.uniform(-4.0, -2.0));
                let x = c.map(|m| Interval::new(m - w, m + w));
                let (cs, evq) = ev.shifted(&c).unwrap();
                // the centre values from Q hold V(c), ∇V(c)
                let (vc, gc) = evq.centre_values();
                let (pv, pg) = v_gradient(b, &p, &c);
                assert!((vc.lo - 1e-9..=vc.hi + 1e-9).contains(&pv), "{b:?} V(c)");
                for a in 0..3 {
                    assert!(
                        gc[a].lo - 1e-9 <= pg[a] && pg[a] <= gc[a].hi + 1e-9,
                        "{b:?} ∇V(c)"
                    );
                    assert!(gc[a].hi - gc[a].lo < 1e-9 * (1.0 + pg[a].abs()));
                }
                let d = [0, 1, 2].map(|a| x[a] - Interval::point(cs[a]));
                let (v, g, part) = evq.v_grad_partial(&d, None);
                let h = evq.hess(&part);
                let (vd, _, partd) = ev.v_grad_partial(&x, None);
                let _ = ev.hess(&partd);
                ws += v.hi - v.lo;
                wd += vd.hi - vd.lo;
                assert!(
                    v.hi - v.lo <= (vd.hi - vd.lo) * 1.000001 + 1e-12,
                    "{b:?}: {v:?} vs {vd:?}"
                );
                for _ in 0..4 {
                    let e = [0, 1, 2].map(|a| c[a] + w * rng.uniform(-1.0, 1.0));
                    let (pv, pg, ph) = v_hessian(b, &p, &e);
                    let tol = 1e-11 * (1.0 + pv.abs());
                    assert!(v.lo <= pv + tol && pv - tol <= v.hi, "{b:?} V {v:?} {pv}");
                    for a in 0..3 {
                        assert!(
                            g[a].lo <= pg[a] + 1e-9 && pg[a] - 1e-9 <= g[a].hi,
                            "{b:?} grad"
                        );
                        for k in 0..3 {
                            assert!(
                                h[a][k].lo <= ph[a][k] + 1e-8 && ph[a][k] - 1e-8 <= h[a][k].hi,
                                "{b:?} hess"
                            );
                        }
                    }
                }
            }
            // measured (this P): lifted 1.5×, quartic 3.0×, sextic 5.3× (more products that cancel)
            let gain = if b == Basis::Lifted { 1.2 } else { 2.0 };
            assert!(ws * gain < wd, "{b:?}: shifted widths {ws} vs direct {wd}");
        }
    }

    /// The hand-written `∂F/∂e` encloses the duals' and the duals' enclose the exact values.
    #[test]
    fn hand_written_rhs_jacobian_matches_the_duals() {
        let mut rng = Rng(41);
        let gains = Gains::PAPER;
        for _ in 0..500 {
            let th = Theta {
                v_ref: rng.uniform(0.0, 1.5),
                omega_ref: rng.uniform(-1.0, 1.0),
                sigma: rng.uniform(-1.0, 1.0),
            };
            let c = [
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-3.0, 3.0),
            ];
            let w = 10f64.powf(rng.uniform(-9.0, -1.0));
            let x = c.map(|m| Interval::new(m - w, m + w));
            let (s, co) = x[2].sin_cos();
            let (f, jf) = rhs_jacobian(&gains, &th, &x, s, co);
            let zero = Interval::point(0.0);
            let sd = Dual {
                v: s,
                d: [zero, zero, co],
            };
            let cd = Dual {
                v: co,
                d: [zero, zero, -s],
            };
            let fd = error_rhs_with_trig(&gains, &th, &Dual::variables(&x), sd, cd);
            for b in 0..3 {
                assert_eq!(f[b], fd[b].v);
                for a in 0..3 {
                    close(&jf[b][a], &fd[b].d[a], "dF/de");
                }
            }
            // finite differences of the f64 dynamics at the centre
            let h = 1e-6;
            for a in 0..3 {
                let (mut ep, mut em) = (c, c);
                ep[a] += h;
                em[a] -= h;
                let (fp, fm) = (error_rhs(&gains, &th, &ep), error_rhs(&gains, &th, &em));
                for b in 0..3 {
                    let fdiff = (fp[b] - fm[b]) / (2.0 * h);
                    assert!(
                        jf[b][a].lo - 1e-6 <= fdiff && fdiff <= jf[b][a].hi + 1e-6,
                        "∂F{b}/∂e{a}"
                    );
                }
            }
        }
    }
}
