//! Tests of the bases, their derivatives, the dynamics and ψ's coefficients.

use super::*;
use crate::interval::Interval;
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

#[test]
fn closed_form_derivatives_equal_the_nested_duals_of_eval() {
    let mut rng = Rng(5);
    for b in ALL_BASES {
        let Some(_) = b.monomials() else {
            assert_eq!(b, Basis::Trig);
            continue;
        };
        for _ in 0..20 {
            let e = [
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            ];
            let (z, j, h) = b.poly_derivatives(&e).unwrap();
            let zd = b.eval(&Dual::<Dual<f64>>::variables2(&e));
            assert_eq!(z, b.eval(&e), "{}", b.name());
            for k in 0..z.len() {
                assert_eq!(z[k], zd[k].v.v);
                let hd = [zd[k].d[0].d, zd[k].d[1].d, zd[k].d[2].d];
                if matches!(b.monomials().unwrap()[k], Mono::Cubic(..)) {
                    // the duals' product rule sums the same terms in another order
                    let near = |x: f64, y: f64| (x - y).abs() <= 1e-14 * (1.0 + y.abs());
                    for a in 0..3 {
                        assert!(near(j[k][a], zd[k].v.d[a]), "{} J row {k}", b.name());
                        for c in 0..3 {
                            assert!(near(h[k][a][c], hd[a][c]), "{} H row {k}", b.name());
                        }
                    }
                } else {
                    assert_eq!(j[k], zd[k].v.d, "{} J row {k}", b.name());
                    assert_eq!(h[k], hd);
                }
            }
            // interval enclosures contain the point values
            let x = e.map(|c| Interval::new(c - 0.1, c + 0.1));
            let (zi, ji, hi) = b.poly_derivatives(&x).unwrap();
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
