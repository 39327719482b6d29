//! Tests of the bases, their derivatives, the dynamics and ψ's coefficients.

#![allow(clippy::needless_range_loop)] // index loops read like the sums

use super::legacy::Old;
use super::*;
use crate::interval::{Dual, Interval};
use nalgebra::Vector3;

use crate::exact::tests::Rng;

fn random_p(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in i..n {
            let x = rng.uniform(-1.0, 1.0);
            p[i * n + j] = x;
            p[j * n + i] = x;
        }
    }
    p
}

#[test]
fn names_round_trip_and_serde_uses_them() {
    for b in ALL_BASES {
        assert_eq!(Basis::parse(b.name()), Some(b));
        assert_eq!(
            serde_json::to_string(&b).unwrap(),
            format!("\"{}\"", b.name())
        );
        assert_eq!(b.eval(&[0.1, 0.2, 0.3]).len(), b.dim());
    }
}

#[test]
fn error_rhs_matches_the_model() {
    let mut rng = Rng(1);
    let gains = Gains::new(1.3, 7.0, 0.9).unwrap();
    for _ in 0..1000 {
        let th = Theta {
            v_ref: rng.uniform(0.1, 1.0),
            omega_ref: rng.uniform(-1.0, 1.0),
            sigma: rng.uniform(-1.0, 1.0),
        };
        let e = [
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-4.0, 4.0),
        ];
        let mine = error_rhs(&gains, &th, &e);
        let model = crate::model::error_rhs(&gains, &th, &Vector3::new(e[0], e[1], e[2]));
        for i in 0..3 {
            assert!((mine[i] - model[i]).abs() <= 1e-13 * (1.0 + model[i].abs()));
        }
        let iv = error_rhs(&gains, &th, &e.map(Interval::point));
        for i in 0..3 {
            assert!(iv[i].contains(model[i]) || (iv[i].mid() - model[i]).abs() < 1e-14);
        }
    }
}

/// The table's `J_z`, `∇²z` are the nested duals of `z` (an independent differentiation of
/// the same entries): equal in f64 for the entries of degree ≤ 2 and trig (the duals add
/// exact zeros), to 1e-14 for the cubic monomials (the duals' product rule sums the same
/// terms in another order); on boxes the enclosures contain the point values.
#[test]
fn table_derivatives_are_the_nested_duals_of_z() {
    let mut rng = Rng(5);
    for b in ALL_BASES {
        let t = b.table();
        for _ in 0..200 {
            let e = [
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            ];
            let (z, j, h) = b.second_derivatives(&e);
            let zd = b.eval(&Dual::<Dual<f64>>::variables2(&e));
            assert_eq!(z, b.eval(&e), "{}", b.name());
            for k in 0..z.len() {
                assert_eq!(z[k], zd[k].v.v);
                let hd = [zd[k].d[0].d, zd[k].d[1].d, zd[k].d[2].d];
                let cubic = t.exponents().is_some_and(|m| m[k].iter().sum::<u8>() == 3);
                if cubic {
                    let near = |x: f64, y: f64| (x - y).abs() <= 1e-14 * (1.0 + y.abs());
                    for a in 0..3 {
                        assert!(near(j[k][a], zd[k].v.d[a]), "{} J row {k}", b.name());
                        for c in 0..3 {
                            assert!(near(h[k][a][c], hd[a][c]), "{} H row {k}", b.name());
                        }
                    }
                } else {
                    assert_eq!(j[k], zd[k].v.d, "{} J row {k}", b.name());
                    assert_eq!(h[k], hd, "{} H row {k}", b.name());
                }
                // outside the table's sparsity the duals are exactly 0
                for a in 0..3 {
                    if !t.depends(k, a) {
                        assert_eq!(zd[k].v.d[a], 0.0, "{} ∂z_{k}/∂e{a}", b.name());
                    }
                    for c in a..3 {
                        if !t.hess().iter().any(|x| (x.k, x.a, x.b) == (k, a, c)) {
                            assert_eq!(hd[a][c], 0.0, "{} ∂²z_{k}/∂e{a}∂e{c}", b.name());
                        }
                    }
                }
            }
            // interval enclosures contain the point values
            let x = e.map(|c| Interval::new(c - 0.1, c + 0.1));
            let (zi, ji, hi) = b.second_derivatives(&x);
            for k in 0..z.len() {
                assert!(zi[k].contains(z[k]));
                for a in 0..3 {
                    assert!(ji[k][a].contains(j[k][a]));
                    for c in 0..3 {
                        assert!(hi[k][a][c].contains(h[k][a][c]));
                    }
                }
            }
        }
    }
}

#[test]
fn gradient_hessian_and_coefficients_match_finite_differences() {
    let mut rng = Rng(2);
    let gains = Gains::PAPER;
    let th = Theta {
        v_ref: 0.6,
        omega_ref: 0.1,
        sigma: -0.05,
    };
    for b in ALL_BASES {
        let p = random_p(&mut rng, b.dim());
        for _ in 0..20 {
            let e = [
                rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5),
                rng.uniform(-1.0, 1.0),
            ];
            let (v, g, h) = v_hessian(b, &p, &e);
            assert!((v - v_value(b, &p, &e)).abs() < 1e-12);
            let (_, g2) = v_gradient(b, &p, &e);
            let hstep = 1e-6;
            for a in 0..3 {
                assert!((g[a] - g2[a]).abs() < 1e-12);
                let mut ep = e;
                let mut em = e;
                ep[a] += hstep;
                em[a] -= hstep;
                let fd = (v_value(b, &p, &ep) - v_value(b, &p, &em)) / (2.0 * hstep);
                assert!((fd - g[a]).abs() < 1e-6, "{} dV/de{a}", b.name());
                let (_, gp) = v_gradient(b, &p, &ep);
                let (_, gm) = v_gradient(b, &p, &em);
                for c in 0..3 {
                    let fd = (gp[c] - gm[c]) / (2.0 * hstep);
                    assert!((fd - h[a][c]).abs() < 1e-5, "{} H[{a}][{c}]", b.name());
                }
            }
            let cand = ShellCandidate {
                basis: b,
                p: p.clone(),
                alpha: 0.3,
                gamma_b: 1.2,
                gains,
                pbox: ParamBox::new(0.6, 0.6, 0.1, 0.05).unwrap(),
            };
            let m = psi_coefficients(b, &gains, &th, 0.3, &e);
            let lin: f64 = m.iter().zip(&p).map(|(a, b)| a * b).sum::<f64>() - 0.3;
            assert!((lin - cand.psi(&th, &e)).abs() < 1e-10);
        }
    }
}

// ---- the derived tables against the hand-written forms (issue 17, item 5) ----

/// Points where the derived forms are compared with the hand-written ones: 0, the unit
/// vectors, and random points at scales from 1e-8 to 10.
fn sample_points(rng: &mut Rng, count: usize) -> Vec<[f64; 3]> {
    let mut pts = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    while pts.len() < count {
        let s = 10f64.powf(rng.uniform(-8.0, 1.0));
        pts.push([0, 1, 2].map(|_| s * rng.uniform(-1.0, 1.0)));
    }
    pts
}

/// Boxes `c ± w` about the sample points, widths from 1e-12 to 1 (and point boxes).
fn sample_boxes(rng: &mut Rng, count: usize) -> Vec<[Interval; 3]> {
    sample_points(rng, count)
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let w = if i % 7 == 0 {
                0.0
            } else {
                10f64.powf(rng.uniform(-12.0, 0.0))
            };
            c.map(|m| Interval::new(m - w, m + w))
        })
        .collect()
}

fn same_f64(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn same_iv(a: Interval, b: Interval) -> bool {
    same_f64(a.lo, b.lo) && same_f64(a.hi, b.hi)
}

/// The full Hessians `∂²z_k/∂e²` from a table's entries `hz` (zeros elsewhere).
fn full_hessians<T: Scalar>(t: &Table, hz: &[T]) -> Vec<[[T; 3]; 3]> {
    let zero = T::from_f64(0.0);
    let mut h = vec![[[zero; 3]; 3]; t.n];
    for (i, e) in t.hess().iter().enumerate() {
        h[e.k][e.a][e.b] = hz[i];
        h[e.k][e.b][e.a] = hz[i];
    }
    h
}

/// The derived tables say what the hand-written ones say: the length, the monomials (as
/// factor lists), the degrees, the indices of `e`, which derivatives are nonzero, the
/// shift closure.
#[test]
fn derived_tables_match_the_hand_written_monomial_lists() {
    for b in ALL_BASES {
        let t = b.table();
        assert_eq!(t.n, Old(b).dim(), "{b:?}");
        assert_eq!(t.lin, Old(b).linear_indices(), "{b:?}");
        assert_eq!(t.e_linear, Old(b).contains_e_linearly(), "{b:?}");
        let degrees = t
            .exponents()
            .map(|ex| ex.iter().map(|m| (m[0] + m[1] + m[2]) as i32).collect());
        assert_eq!(degrees, Old(b).degrees(), "{b:?}");
        let factors = t.exponents().map(|ex| {
            ex.iter()
                .map(|m| {
                    (0..3)
                        .flat_map(|a| std::iter::repeat_n(a, m[a] as usize))
                        .collect::<Vec<usize>>()
                })
                .collect::<Vec<_>>()
        });
        let Some(monos) = Old(b).monomials() else {
            assert_eq!((b, factors), (Basis::Trig, None));
            assert!(t.shift().is_empty());
            continue;
        };
        let factors = factors.unwrap();
        assert_eq!(factors.len(), monos.len());
        assert_eq!(
            Some(factors.clone()),
            Old(b).shift_monomials().or(
                // the quadratic has no shift table, its monomials are e1, e2, e3
                (b == Basis::Quadratic).then(|| vec![vec![0], vec![1], vec![2]])
            )
        );
        assert_eq!(
            t.shift().is_empty(),
            Old(b).shift_monomials().is_none(),
            "{b:?}"
        );
        for (k, m) in monos.iter().enumerate() {
            for a in 0..3 {
                assert_eq!(t.depends(k, a), m.contains(a), "{b:?} J {k} {a}");
                for c in a..3 {
                    let listed = t.hess().iter().any(|h| (h.k, h.a, h.b) == (k, a, c));
                    assert_eq!(listed, m.second_nonzero(a, c), "{b:?} H {k} {a} {c}");
                }
            }
        }
    }
}

/// The derived `z` is the hand-written [`Basis::eval`], bit for bit, in f64 and intervals.
#[test]
fn derived_z_is_the_hand_written_z() {
    let mut rng = Rng(71);
    for b in ALL_BASES {
        let t = b.table();
        for e in sample_points(&mut rng, 400) {
            let old = Old(b).eval(&e);
            let mut z = [0.0; NMAX];
            t.z_into(&e, None, &mut z);
            let d = t.derivs(&e, None);
            for k in 0..t.n {
                assert!(
                    same_f64(z[k], old[k]) && same_f64(d.z[k], old[k]),
                    "{b:?} z_{k}"
                );
            }
        }
        for x in sample_boxes(&mut rng, 400) {
            let old = Old(b).eval(&x);
            let mut z = [Interval::point(0.0); NMAX];
            t.z_into(&x, None, &mut z);
            let d = t.derivs(&x, None);
            for k in 0..t.n {
                assert!(
                    same_iv(z[k], old[k]) && same_iv(d.z[k], old[k]),
                    "{b:?} z_{k}"
                );
            }
        }
    }
}

/// The derived `J_z`, `∇²z` of the polynomial bases are the hand-written closed forms
/// ([`Basis::second_derivatives`]), bit for bit in f64 and intervals, except that a cubic
/// monomial's derivative `1 · z_j` is `z_j` without the hand-written product by 1 (one
/// outward rounding less); the trig closed form
/// equals the nested duals of [`Basis::eval`] in f64 and, on boxes, contains the point values
/// and is no wider than the duals' enclosure (which multiply by exact zeros and ones).
#[test]
fn derived_derivatives_are_the_hand_written_ones() {
    let mut rng = Rng(73);
    for b in ALL_BASES {
        let t = b.table();
        for e in sample_points(&mut rng, 400) {
            let (z, j, h) = Old(b).second_derivatives(&e);
            let d = t.derivs(&e, None);
            let dh = full_hessians(t, &d.hz);
            for k in 0..t.n {
                assert!(same_f64(d.z[k], z[k]), "{b:?} z_{k}");
                for a in 0..3 {
                    if b == Basis::Trig {
                        // the duals add exact zeros (signed zeros may differ)
                        assert_eq!(d.j[k][a], j[k][a], "{b:?} J {k} {a}");
                    } else {
                        assert!(same_f64(d.j[k][a], j[k][a]), "{b:?} J {k} {a}");
                    }
                    for c in 0..3 {
                        if b == Basis::Trig {
                            assert_eq!(dh[k][a][c], h[k][a][c], "{b:?} H {k} {a} {c}");
                        } else {
                            assert!(same_f64(dh[k][a][c], h[k][a][c]), "{b:?} H {k} {a} {c}");
                        }
                    }
                }
            }
        }
        for x in sample_boxes(&mut rng, 400) {
            let (z, j, h) = Old(b).second_derivatives(&x);
            let d = t.derivs(&x, None);
            let dh = full_hessians(t, &d.hz);
            let mid = x.map(|v| v.mid());
            let (pz, pj, ph) = Old(b).second_derivatives(&mid);
            for k in 0..t.n {
                assert!(same_iv(d.z[k], z[k]), "{b:?} z_{k}");
                let pairs = (0..3).map(|a| (d.j[k][a], j[k][a], pj[k][a])).chain(
                    (0..9).map(|i| (dh[k][i / 3][i % 3], h[k][i / 3][i % 3], ph[k][i / 3][i % 3])),
                );
                for (new, old, point) in pairs {
                    if b == Basis::Trig {
                        assert!(new.contains(point), "{b:?} {new:?} ∌ {point}");
                        assert!(
                            new.lo >= old.lo && new.hi <= old.hi,
                            "{b:?} {new:?} wider than {old:?}"
                        );
                    } else if !same_iv(new, old) {
                        // the one change: a cubic monomial's derivative `1 · z_j` is `z_j`,
                        // without the hand-written form's product by 1 (one rounding)
                        let cubic = t.exponents().unwrap()[k].iter().sum::<u8>() == 3;
                        assert!(
                            cubic && same_iv(new.mul_f64(1.0), old),
                            "{b:?} entry of {k}: {new:?} vs {old:?}"
                        );
                    }
                }
                assert!(d.z[k].contains(pz[k]));
            }
        }
    }
}

/// The public functions, now on the tables, give what the hand-written code gave: `z`,
/// `J_z`, `∇²z`, `V`, `∇V`, `∇²V` bit for bit for the polynomial bases in f64 and in
/// intervals (the sextic's `∇V`, `∇²V` enclosures no wider: see
/// [`derived_derivatives_are_the_hand_written_ones`]);
/// for trig equal in f64 (the hand-written path summed the same terms with exact zeros
/// between them) and on boxes no wider (the duals' products with 0 and 1 each cost an
/// outward rounding).
#[test]
fn public_functions_on_the_tables_give_the_hand_written_results() {
    let mut rng = Rng(79);
    for b in ALL_BASES {
        let p = random_p(&mut rng, b.dim());
        for e in sample_points(&mut rng, 300) {
            assert_eq!(b.dim(), Old(b).dim());
            let (z, j) = b.jacobian(&e);
            let (oz, oj) = Old(b).jacobian(&e);
            let (v, g, h) = v_hessian(b, &p, &e);
            let (ov, og, oh) = legacy::v_hessian(b, &p, &e);
            let news = z.iter().chain(j.iter().flatten()).chain([&v]).chain(&g);
            let olds = oz.iter().chain(oj.iter().flatten()).chain([&ov]).chain(&og);
            let news = news.chain(h.iter().flatten()).copied().collect::<Vec<_>>();
            let olds = olds.chain(oh.iter().flatten()).copied().collect::<Vec<_>>();
            for (x, y) in news.iter().zip(&olds) {
                if b == Basis::Trig {
                    assert_eq!(x, y, "{b:?} at {e:?}");
                } else {
                    assert!(same_f64(*x, *y), "{b:?} at {e:?}: {x} vs {y}");
                }
            }
        }
        for x in sample_boxes(&mut rng, 300) {
            let (v, g, h) = v_hessian(b, &p, &x);
            let (ov, og, oh) = legacy::v_hessian(b, &p, &x);
            let (pv, pg, ph) = v_hessian(b, &p, &x.map(|c| c.mid()));
            let news = [v].into_iter().chain(g).chain(h.into_iter().flatten());
            let olds = [ov].into_iter().chain(og).chain(oh.into_iter().flatten());
            let points = [pv].into_iter().chain(pg).chain(ph.into_iter().flatten());
            for ((new, old), point) in news.zip(olds).zip(points) {
                if b == Basis::Trig {
                    let tol = 1e-12 * (1.0 + point.abs());
                    assert!(new.lo <= point + tol && point - tol <= new.hi, "{b:?}");
                    assert!(
                        new.lo >= old.lo && new.hi <= old.hi,
                        "{b:?}: {new:?} {old:?}"
                    );
                } else if b == Basis::Sextic {
                    // its cubic monomials' derivatives lost a product by 1 (one rounding)
                    assert!(new.contains(point) || (new.mid() - point).abs() < 1e-9);
                    assert!(
                        new.lo >= old.lo && new.hi <= old.hi,
                        "{b:?}: {new:?} {old:?}"
                    );
                } else {
                    assert!(same_iv(new, old), "{b:?}: {new:?} vs {old:?}");
                }
            }
        }
    }
}
