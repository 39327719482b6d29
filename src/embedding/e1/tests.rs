use super::*;
use crate::embedding::e0_vertices;
use crate::model::{f as model_f, Theta};

use crate::exact::tests::Rng;

fn general_box() -> ParamBox {
    ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap()
}

fn straight_boxes() -> Vec<ParamBox> {
    vec![
        ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
        ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap(),
        ParamBox::new(0.3, 0.3, 0.0, 0.5).unwrap(),
    ]
}

/// A sample of `e` in the domain: uniform in the box, or one of its corners.
fn sample_e(rng: &mut Rng, dom: &E1Domain) -> Vector3<f64> {
    match dom {
        E1Domain::Box(d) => Vector3::from_fn(|i, _| rng.with_ends(-d[i], d[i])),
    }
}

fn sample_theta(rng: &mut Rng, b: &ParamBox) -> Theta {
    Theta {
        v_ref: rng.with_ends(b.mu(), b.m_v()),
        omega_ref: rng.with_ends(-b.m_omega(), b.m_omega()),
        sigma: rng.with_ends(-b.m_sigma(), b.m_sigma()),
    }
}

/// Tensor-product weights of `x` in the corners of `iv` (order of [`e1_corners`]); `None` if
/// a used parameter lies outside its interval by more than the f64 evaluation error of the
/// sample itself (a few ulps: at box corners the true value may sit exactly on an end).
fn hull_weights(f: Factorization, iv: &E1Intervals, x: &E1Params<f64>) -> Option<Vec<f64>> {
    let mut w = vec![1.0];
    for &p in f.params() {
        let [lo, hi] = *iv.get(p);
        let xv = *x.get(p);
        let tol = 8.0 * f64::EPSILON * (1.0 + xv.abs());
        if !(lo - tol <= xv && xv <= hi + tol) {
            return None;
        }
        if lo != hi {
            let lam = ((xv - lo) / (hi - lo)).clamp(0.0, 1.0);
            w = w.iter().flat_map(|&a| [a * (1.0 - lam), a * lam]).collect();
        }
    }
    Some(w)
}

fn domains() -> Vec<E1Domain> {
    vec![
        E1Domain::ball(0.02),
        E1Domain::ball(0.3),
        E1Domain::Box([0.4, 0.1, 1.2]),
        E1Domain::Box([0.5, 0.5, 3.0]),
    ]
}

/// (a) f(θ, e) = Ã(θ, e) e, the parameters lie in their intervals, and Ã is the multilinear
/// convex combination of the listed vertices — for every factorization, on boxes, with box
/// corners and corners of Θ among the samples.
#[test]
fn factorization_is_exact_and_inside_the_vertex_hull() {
    let mut rng = Rng(11);
    let gains = Gains::PAPER;
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let mut boxes = straight_boxes();
    boxes.push(general_box());
    boxes.push(ParamBox::paper());
    for doms in [domains()] {
        for dom in &doms {
            for b in &boxes {
                for fac in Factorization::ALL {
                    let iv = e1_intervals(&gains, b, dom, fac).unwrap();
                    let verts = e1_vertices(&gains, &iv, fac);
                    for _ in 0..300 {
                        let e = sample_e(&mut rng, dom);
                        let th = sample_theta(&mut rng, b);
                        let x = E1Params::at(&gains, &th, &e);
                        let a = e1_vertex(fac, &k1, &k2, &k3, &x);
                        let a = Matrix3::from_fn(|i, j| a[i][j]);
                        let err = (a * e - model_f(&gains, &th, &e)).abs().max();
                        assert!(
                            err < 1e-13,
                            "{} f = Ãe off by {err:e} at e = {e:?}",
                            fac.name()
                        );
                        let w = hull_weights(fac, &iv, &x).unwrap_or_else(|| {
                            panic!(
                                "{}: a parameter leaves its interval: {x:?} vs {iv:?} (e = {e:?})",
                                fac.name()
                            )
                        });
                        assert_eq!(w.len(), verts.len());
                        let hull: Matrix3<f64> = w.iter().zip(&verts).map(|(wi, v)| v * *wi).sum();
                        let herr = (hull - a).abs().max();
                        assert!(
                            herr < 1e-11 * (1.0 + a.abs().max()),
                            "{}: hull {herr:e}",
                            fac.name()
                        );
                    }
                }
            }
        }
    }
}

/// The hull test above would also pass with absurdly wide intervals; this checks a wrong
/// factorization is caught: dropping the `v c(e3)` term breaks `f = Ãe` far above 1e-13.
#[test]
fn a_wrong_factorization_fails_the_identity() {
    let gains = Gains::PAPER;
    let th = Theta {
        v_ref: 0.6,
        omega_ref: 0.1,
        sigma: 0.05,
    };
    let e = Vector3::new(0.1, -0.2, 0.3);
    let mut x = E1Params::at(&gains, &th, &e);
    x.c = 0.0;
    let a = e1_vertex(Factorization::Bilinear, &1.0, &22.0, &0.8, &x);
    let a = Matrix3::from_fn(|i, j| a[i][j]);
    assert!((a * e - model_f(&gains, &th, &e)).abs().max() > 1e-3);
}

/// (b) Interval ends are outward (and tight) against f64 evaluations of the same bounds.
#[test]
fn intervals_are_outward_and_tight() {
    let gains = Gains::PAPER;
    let b = general_box();
    for d3 in [1e-12, 0.05, 0.5, 2.0, 2.3311, 2.5, 3.1] {
        let d = [0.1, 0.2, d3];
        let iv = e1_intervals(&gains, &b, &E1Domain::Box(d), Factorization::Bilinear).unwrap();
        let s = d3.sin() / d3;
        assert!(
            iv.s[0] <= s && iv.s[0] > s - 1e-14,
            "s_lo {} vs {s}",
            iv.s[0]
        );
        assert_eq!(iv.s[1], 1.0);
        // sup of |c| over [0, d3] on a fine grid (|c| peaks near 2.3311 inside (0, π))
        let cmax = (0..=20000)
            .map(|k| d3 * k as f64 / 20000.0)
            .filter(|&x| x > 0.0)
            .map(|x| (1.0 - x.cos()) / x)
            .fold(0.0, f64::max);
        assert!(
            iv.c[1] >= cmax && iv.c[1] < cmax + 1e-8 + 1e-12,
            "c_hi {} vs {cmax}",
            iv.c[1]
        );
        assert_eq!(iv.c[0], -iv.c[1]);
        let w = b.m_omega() + gains.k2() * b.m_v() * d[1] + gains.k3() * d3;
        assert!(iv.omega[1] >= w && iv.omega[1] <= w * (1.0 + 4.0 * f64::EPSILON));
        assert!(iv.omega[0] <= -w && iv.omega[0] >= -w * (1.0 + 4.0 * f64::EPSILON));
        let w1 = b.m_omega() + gains.k2() * b.m_v() * d[1];
        assert!(iv.omega1[1] >= w1 && iv.omega1[1] <= w1 * (1.0 + 4.0 * f64::EPSILON));
        assert!(iv.p[0] <= b.mu() * s && iv.p[1] == b.m_v());
        assert!(iv.q[1] >= b.m_v() * cmax);
        assert!(iv.r1[1] >= gains.k3() * d[1] + b.m_v() * cmax);
        let ulps = 4.0 * f64::EPSILON;
        assert!(iv.r2[0] <= b.mu() * s - gains.k3() * d[0] + ulps);
        assert!(iv.r2[1] >= (b.m_v() + gains.k3() * d[0]) * (1.0 - ulps));
        assert_eq!(iv.v, [b.mu(), b.m_v()]);
        assert_eq!(iv.sigma, [-b.m_sigma(), b.m_sigma()]);
    }
}

fn claim_index(fac: Factorization, p: E1Param, upper: bool) -> usize {
    let k = fac.params().iter().position(|&q| q == p).unwrap();
    1 + 2 * k + usize::from(upper)
}

/// (c) The exact check accepts what `e1_intervals` computes, for every factorization and
/// domain kind.
#[test]
fn exact_check_accepts_computed_intervals() {
    let gains = Gains::PAPER;
    let mut boxes = straight_boxes();
    boxes.push(general_box());
    for dom in domains() {
        for b in &boxes {
            for fac in Factorization::ALL {
                let iv = e1_intervals(&gains, b, &dom, fac).unwrap();
                let checks = check_intervals_exact(&gains, b, &dom, &iv, fac);
                assert_eq!(checks.len(), 1 + 2 * fac.params().len());
                for c in &checks {
                    assert!(c.passed, "{}: {} ({})", fac.name(), c.claim, c.detail);
                }
            }
        }
    }
}

/// (c) Shrinking either end of parameter `p` by 1e-9 (relative) makes exactly the claim for
/// that end fail, on two boxes, for every factorization that uses `p`.
fn shrink_is_rejected(p: E1Param) {
    let gains = Gains::PAPER;
    let b = general_box();
    let doms = [
        E1Domain::Box([0.1, 0.05, 0.4]),
        E1Domain::Box([0.2, 0.3, 0.3]),
    ];
    let mut tested = 0;
    for dom in &doms {
        for fac in Factorization::ALL
            .into_iter()
            .filter(|f| f.params().contains(&p))
        {
            let iv = e1_intervals(&gains, &b, dom, fac).unwrap();
            for upper in [false, true] {
                let mut bad = iv;
                let end = &mut bad.get_mut(p)[usize::from(upper)];
                assert!(*end != 0.0);
                *end += if upper { -1e-9 } else { 1e-9 } * end.abs();
                let checks = check_intervals_exact(&gains, &b, dom, &bad, fac);
                let idx = claim_index(fac, p, upper);
                for (i, c) in checks.iter().enumerate() {
                    assert_eq!(
                        c.passed,
                        i != idx,
                        "{} {}: claim {} ({})",
                        fac.name(),
                        p.name(),
                        c.claim,
                        c.detail
                    );
                }
                tested += 1;
            }
        }
    }
    assert!(tested >= 4);
}

#[test]
fn shrunk_v_is_rejected() {
    shrink_is_rejected(E1Param::V);
}
#[test]
fn shrunk_omega_is_rejected() {
    shrink_is_rejected(E1Param::Omega);
}
#[test]
fn shrunk_sigma_is_rejected() {
    shrink_is_rejected(E1Param::Sigma);
}
#[test]
fn shrunk_s_is_rejected() {
    shrink_is_rejected(E1Param::S);
}
#[test]
fn shrunk_c_is_rejected() {
    shrink_is_rejected(E1Param::C);
}
#[test]
fn shrunk_p_is_rejected() {
    shrink_is_rejected(E1Param::P);
}
#[test]
fn shrunk_q_is_rejected() {
    shrink_is_rejected(E1Param::Q);
}
#[test]
fn shrunk_omega1_is_rejected() {
    shrink_is_rejected(E1Param::Omega1);
}
#[test]
fn shrunk_r1_is_rejected() {
    shrink_is_rejected(E1Param::R1);
}
#[test]
fn shrunk_r2_is_rejected() {
    shrink_is_rejected(E1Param::R2);
}

/// (c) Intervals computed for a smaller domain or another box do not pass for a larger one;
/// an invalid domain fails the first claim.
#[test]
fn exact_check_rejects_intervals_of_another_domain() {
    let gains = Gains::PAPER;
    let b = general_box();
    let small = e1_intervals(&gains, &b, &E1Domain::ball(0.1), Factorization::Bilinear).unwrap();
    let checks = check_intervals_exact(
        &gains,
        &b,
        &E1Domain::ball(0.1000001),
        &small,
        Factorization::Bilinear,
    );
    let failed: Vec<&str> = checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.claim.as_str())
        .collect();
    // both ends of Ω and of c, and the lower end of s
    assert_eq!(failed.len(), 5, "{failed:?}");
    let wider_box = ParamBox::new(0.1, 0.61, 0.7, 0.1).unwrap();
    assert!(check_intervals_exact(
        &gains,
        &wider_box,
        &E1Domain::ball(0.1),
        &small,
        Factorization::Bilinear
    )
    .iter()
    .any(|c| !c.passed));
    let bad = check_intervals_exact(
        &gains,
        &b,
        &E1Domain::ball(3.2),
        &small,
        Factorization::Bilinear,
    );
    assert_eq!(bad.len(), 1);
    assert!(
        !bad[0].passed && bad[0].detail.contains("d3 < π"),
        "{:?}",
        bad[0]
    );
}

/// (d) As the domain shrinks to a point the E1 vertices approach the E0 vertices: s → 1,
/// c → 0, Ω → ω_ref. For the bilinear factorization on any box; for all factorizations on
/// straight boxes (μ = M_v, M_ω = 0), where the independent p, Ω₁, r2 collapse as well.
#[test]
fn vertices_reduce_to_e0_as_the_domain_shrinks() {
    let gains = Gains::PAPER;
    let dom = E1Domain::ball(1e-12);
    let check = |b: &ParamBox, fac: Factorization| {
        let iv = e1_intervals(&gains, b, &dom, fac).unwrap();
        assert!(iv.s[0] > 1.0 - 1e-15 && iv.c[1] < 1e-12);
        assert!((iv.omega[1] - b.m_omega()).abs() < 1e-10);
        let e0 = e0_vertices(&gains, b);
        let e1 = e1_vertices(&gains, &iv, fac);
        let near =
            |a: &Matrix3<f64>, vs: &[Matrix3<f64>]| vs.iter().any(|v| (a - v).abs().max() < 1e-10);
        assert!(
            e1.iter().all(|a| near(a, &e0)),
            "{}: an E1 vertex far from E0",
            fac.name()
        );
        assert!(
            e0.iter().all(|a| near(a, &e1)),
            "{}: an E0 vertex not matched",
            fac.name()
        );
    };
    for b in [general_box(), ParamBox::paper()] {
        check(&b, Factorization::Bilinear);
    }
    for b in straight_boxes() {
        for fac in Factorization::ALL {
            check(&b, fac);
        }
    }
    // and the Standard one genuinely does not reduce when μ < M_v (p independent of v)
    let iv = e1_intervals(&gains, &general_box(), &dom, Factorization::Standard).unwrap();
    let e0 = e0_vertices(&gains, &general_box());
    let far = e1_vertices(&gains, &iv, Factorization::Standard)
        .iter()
        .filter(|a| e0.iter().all(|v| (*a - v).abs().max() > 1e-3))
        .count();
    assert!(far > 0);
}

#[test]
fn vertex_counts_and_order() {
    let gains = Gains::PAPER;
    let b = general_box();
    let dom = E1Domain::ball(0.1);
    for (fac, n) in [
        (Factorization::Standard, 32),
        (Factorization::Bilinear, 32),
        (Factorization::MovedK3, 64),
        (Factorization::MovedK3Skew, 32),
    ] {
        let iv = e1_intervals(&gains, &b, &dom, fac).unwrap();
        let vs = e1_vertices(&gains, &iv, fac);
        assert_eq!(vs.len(), n, "{}", fac.name());
        // first corner: all lower ends; last: all upper ends; second: last parameter's upper end
        let corners = e1_corners(fac, &iv, 0.0);
        let ps = fac.params();
        for &p in ps {
            assert_eq!(*corners[0].get(p), iv.get(p)[0]);
            assert_eq!(*corners[n - 1].get(p), iv.get(p)[1]);
        }
        assert_eq!(
            *corners[1].get(ps[ps.len() - 1]),
            iv.get(ps[ps.len() - 1])[1]
        );
        assert_eq!(*corners[n / 2].get(ps[0]), iv.get(ps[0])[1]);
        // exact vertices agree with the f64 ones to rounding
        let ex = e1_vertices_exact(&gains, &iv, fac).unwrap();
        assert_eq!(ex.len(), n);
        for (a, q) in vs.iter().zip(&ex) {
            for i in 0..3 {
                for j in 0..3 {
                    let x = exact::to_f64(q.get(i, j));
                    assert!((a[(i, j)] - x).abs() <= 4.0 * f64::EPSILON * x.abs());
                }
            }
        }
    }
    // straight box: v is a single point, so half the corners
    let sb = straight_boxes()[0];
    let iv = e1_intervals(&gains, &sb, &dom, Factorization::Bilinear).unwrap();
    assert_eq!(e1_vertices(&gains, &iv, Factorization::Bilinear).len(), 16);
}

#[test]
fn directed_rounding_brackets_rationals() {
    let mut rng = Rng(9);
    for _ in 0..2000 {
        let a = (rng.next_u64() >> 8) as i64 - (1 << 55);
        let b = (rng.next_u64() >> 20) as i64 + 1;
        let x = exact::q_ratio(a, b)
            * exact::q(rng.uniform(-50.0, 50.0).exp2().round().max(1.0)).unwrap();
        let (lo, hi) = (to_f64_down(&x), to_f64_up(&x));
        let (ql, qh) = (exact::q(lo).unwrap(), exact::q(hi).unwrap());
        assert!(ql <= x && x <= qh);
        assert!(lo == hi || hi == lo.next_up());
        assert_eq!(lo == hi, ql == x);
    }
    let third = exact::q_ratio(1, 3);
    assert!(to_f64_down(&third) < 1.0 / 3.0 || to_f64_up(&third) > 1.0 / 3.0);
    assert_eq!(to_f64_down(&exact::q(0.1).unwrap()), 0.1);
    assert_eq!(to_f64_up(&exact::q(-0.1).unwrap()), -0.1);
    let tiny = -exact::q_ratio(1, 3) * exact::q(1e-320).unwrap();
    assert!(to_f64_down(&tiny) < 0.0 && to_f64_up(&tiny) <= 0.0);
}

#[test]
fn invalid_domains_are_errors_naming_the_rule() {
    let gains = Gains::PAPER;
    let b = general_box();
    let f = Factorization::Standard;
    let err = |d: E1Domain| e1_intervals(&gains, &b, &d, f).unwrap_err().to_string();
    assert_eq!(
        err(E1Domain::Box([0.1, 0.1, 3.2])),
        "heading extent d3 = 3.2 violates the rule d3 < π"
    );
    assert_eq!(
        err(E1Domain::Box([-0.1, 0.1, 0.1])),
        "d1 = -0.1 violates the rule d_i >= 0"
    );
    assert_eq!(
        err(E1Domain::Box([0.1, f64::NAN, 0.1])),
        "d2 = NaN is not a finite number"
    );
}
