//! Tests of the bases, their derivatives, the dynamics and ψ's coefficients.

#![allow(clippy::needless_range_loop)] // index loops read like the sums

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
        for e in sample_points(&mut rng, 400) {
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
            // interval enclosures contain the values at points of the box
            let w = 10f64.powf(rng.uniform(-12.0, 0.0));
            let x = e.map(|c| Interval::new(c - w, c + w));
            let (zi, ji, hi) = b.second_derivatives(&x);
            for pt in [e, [0, 1, 2].map(|a| e[a] + w * rng.uniform(-1.0, 1.0))] {
                let (z, j, h) = b.second_derivatives(&pt);
                for k in 0..z.len() {
                    assert!(zi[k].contains(z[k]), "{b:?} z_{k}");
                    for a in 0..3 {
                        assert!(ji[k][a].contains(j[k][a]), "{b:?} J {k} {a}");
                        for c in 0..3 {
                            assert!(hi[k][a][c].contains(h[k][a][c]), "{b:?} H {k} {a} {c}");
                        }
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

/// Points: 0, the unit vectors, and random points at scales from 1e-8 to 10.
fn sample_points(rng: &mut Rng, count: usize) -> Vec<[f64; 3]> {
    let mut pts = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    while pts.len() < count {
        let s = 10f64.powf(rng.uniform(-8.0, 1.0));
        pts.push([0, 1, 2].map(|_| s * rng.uniform(-1.0, 1.0)));
    }
    pts
}

/// The name of a monomial, as `docs/math.md §9` writes it (`e1² e3`, `1`).
fn monomial_name(m: [u8; 3]) -> String {
    let sup = ["", "", "²", "³"];
    let parts: Vec<String> = (0..3)
        .filter(|&a| m[a] > 0)
        .map(|a| format!("e{}{}", a + 1, sup[m[a] as usize]))
        .collect();
    if parts.is_empty() {
        "1".into()
    } else {
        parts.join(" ")
    }
}

/// The order of `z` is the documented one (`docs/math.md §9`, the `Basis` variants): the
/// committed certificate files store `P` in it, so a table may only ever grow at its end.
#[test]
fn the_order_of_z_is_the_documented_one() {
    let quartic = "1, e1, e2, e3, e1², e2², e3², e1 e2, e1 e3, e2 e3";
    let cubics = "e1³, e2³, e3³, e1² e2, e1² e3, e1 e2², e2² e3, e1 e3², e2 e3², e1 e2 e3";
    for (b, want) in [
        (Basis::Quadratic, "e1, e2, e3".to_string()),
        (
            Basis::Lifted,
            "1, e1, e2, e3, e1 e3, e2 e3, e3²".to_string(),
        ),
        (Basis::Quartic, quartic.to_string()),
        (Basis::Sextic, format!("{quartic}, {cubics}")),
    ] {
        let exps = b.table().exponents().expect("a polynomial basis");
        let names: Vec<String> = exps.iter().map(|&m| monomial_name(m)).collect();
        assert_eq!(names.join(", "), want, "{b:?}");
        assert_eq!(b.dim(), exps.len());
        let degrees: Vec<i32> = exps.iter().map(|m| (m[0] + m[1] + m[2]) as i32).collect();
        assert_eq!(b.degrees(), Some(degrees));
    }
    assert!(Basis::Trig.table().exponents().is_none() && Basis::Trig.degrees().is_none());
    assert_eq!(Basis::Trig.dim(), 7);
}

/// `z` is the product of the listed monomials (`e1^a1 e2^a2 e3^a3` by `powi`), and the trig
/// `z` its formula; on boxes the enclosures hold the values at points of the box. The
/// indices of `e` and the e-linearity are where the monomials say.
#[test]
fn z_is_the_product_of_the_listed_monomials() {
    let mut rng = Rng(71);
    for b in ALL_BASES {
        let t = b.table();
        for e in sample_points(&mut rng, 400) {
            let z = b.eval(&e);
            let want: Vec<f64> = match t.exponents() {
                Some(exps) => exps
                    .iter()
                    .map(|m| (0..3).map(|a| e[a].powi(m[a] as i32)).product())
                    .collect(),
                None => {
                    let (s, c) = (e[2].sin(), e[2].cos());
                    vec![1.0, e[0], e[1], s, 1.0 - c, e[1] * s, e[0] * s]
                }
            };
            for k in 0..z.len() {
                assert!(
                    (z[k] - want[k]).abs() <= 4.0 * f64::EPSILON * want[k].abs(),
                    "{b:?} z_{k}: {} vs {}",
                    z[k],
                    want[k]
                );
            }
            for _ in 0..3 {
                let w = 10f64.powf(rng.uniform(-12.0, 0.0));
                let x = e.map(|m| Interval::new(m - w, m + w));
                let zi = b.eval(&x);
                let pt = [0, 1, 2].map(|a| e[a] + w * rng.uniform(-1.0, 1.0));
                for (k, v) in b.eval(&pt).into_iter().enumerate() {
                    assert!(zi[k].contains(v), "{b:?} z_{k}: {:?} ∌ {v}", zi[k]);
                }
            }
        }
        let lin = b.linear_indices();
        if let Some(exps) = t.exponents() {
            for a in 0..3 {
                let mut unit = [0u8; 3];
                unit[a] = 1;
                assert_eq!(exps[lin[a]], unit, "{b:?}");
            }
            assert!(b.contains_e_linearly());
        } else {
            assert_eq!(lin, [1, 2, 3]);
            assert!(!b.contains_e_linearly());
        }
    }
}

/// The tables' sparsity is exact: every derivative the table lists is nonzero somewhere
/// (its values and the unlisted zeros are checked against the nested duals in
/// [`table_derivatives_are_the_nested_duals_of_z`]); the sizes the verifier's fixed arrays
/// hold.
#[test]
fn the_tables_list_exactly_the_nonzero_derivatives() {
    let mut rng = Rng(73);
    let pts = sample_points(&mut rng, 50);
    for b in ALL_BASES {
        let t = b.table();
        let nonzero_somewhere = |f: &dyn Fn(&BasisDerivatives<f64>) -> f64| {
            pts.iter().any(|e| f(&b.second_derivatives(e)) != 0.0)
        };
        for a in 0..3 {
            for &k in t.nz(a) {
                assert!(nonzero_somewhere(&|d| d.1[k][a]), "{b:?} ∂z_{k}/∂e{a}");
            }
        }
        for h in t.hess() {
            assert!(h.a <= h.b);
            assert!(nonzero_somewhere(&|d| d.2[h.k][h.a][h.b]), "{b:?} {h:?}");
        }
        assert!(t.n <= NMAX && t.hess().len() <= table::HMAX && t.shift().len() <= SHIFT_MAX);
    }
    let sextic = Basis::Sextic.table();
    assert_eq!(
        (sextic.n, sextic.hess().len(), sextic.shift().len()),
        (20, 24, 84)
    );
}
