#![allow(clippy::needless_range_loop)] // index loops read like the sums

use super::*;
use crate::exact::{self as ex, Q};
use num_traits::Signed;

use crate::exact::tests::Rng;

fn q(x: f64) -> Q {
    ex::q(x).unwrap()
}

/// `[lo, hi]` contains the exact rational `x`.
fn holds(i: &Interval, x: &Q) -> bool {
    q(i.lo) <= *x && *x <= q(i.hi)
}

#[test]
fn pi_bounds_enclose_pi() {
    assert_eq!(PI_HI, PI_LO.next_up());
    assert!(q(PI_LO) < ex::pi_lower());
    assert!(q(PI_HI) > ex::pi_upper());
    let c1 = q(HALF_PI_C1);
    let two = ex::q_int(2);
    assert!(q(HALF_PI_C2_LO) <= ex::pi_lower() / &two - &c1);
    assert!(q(HALF_PI_C2_HI) >= ex::pi_upper() / &two - &c1);
    // 30 significant bits: k·C1 exact for |k| < 2^23
    assert_eq!((HALF_PI_C1 * 2f64.powi(29)).fract(), 0.0);
}

#[test]
fn arithmetic_encloses_the_exact_result() {
    let mut rng = Rng(7);
    for _ in 0..2000 {
        let a = rng.uniform(-3.0, 3.0);
        let b = rng.uniform(-3.0, 3.0);
        let (ia, ib) = (Interval::point(a), Interval::point(b));
        let (qa, qb) = (q(a), q(b));
        assert!(holds(&(ia + ib), &(&qa + &qb)));
        assert!(holds(&(ia - ib), &(&qa - &qb)));
        assert!(holds(&(ia * ib), &(&qa * &qb)));
        assert!(holds(&ia.mul_f64(b), &(&qa * &qb)));
        assert!(holds(&Dual::constant(ia).mul_f64(b).v, &(&qa * &qb)));
        assert!(holds(&(ia / ib), &(&qa / &qb)));
        let s = Interval::point(a.abs()).sqrt();
        // s.lo² ≤ |a| ≤ s.hi²
        assert!(q(s.lo) * q(s.lo) <= qa.clone().abs());
        assert!(q(s.hi) * q(s.hi) >= qa.abs());
        // the result is only a few ulp wide
        assert!((ia * ib).width() <= 4.0 * f64::EPSILON * (a * b).abs().max(1e-300));
    }
    assert_eq!(
        Interval::point(1.0) / Interval::new(-1.0, 1.0),
        Interval::ENTIRE
    );
    assert_eq!(Interval::new(-2.0, 1.0).sqr().lo, 0.0);
    assert!(Interval::new(-2.0, 1.0).sqr().contains(4.0));
}

#[test]
fn interval_ranges_contain_sampled_values() {
    let mut rng = Rng(11);
    for _ in 0..2000 {
        let a = rng.uniform(-3.0, 3.0);
        let w = rng.uniform(0.0, 1.0);
        let b = rng.uniform(-3.0, 3.0);
        let x = Interval::new(a, a + w);
        let y = Interval::new(b.min(0.5 * b), b.max(0.5 * b));
        for _ in 0..10 {
            let s = rng.uniform(x.lo, x.hi);
            let t = rng.uniform(y.lo, y.hi);
            assert!((x * y).contains(s * t));
            assert!((x + y).contains(s + t));
            assert!((x - y).contains(s - t));
            assert!(x.sqr().contains(s * s));
        }
    }
}

#[test]
fn sin_cos_points_contain_libm_at_100k_random_points() {
    let mut rng = Rng(3);
    let mut worst_width = 0.0f64;
    for n in 0..100_000 {
        // Mostly the range the verifier uses, some far out.
        let x = if n % 10 == 0 {
            rng.uniform(-1e4, 1e4)
        } else {
            rng.uniform(-7.0, 7.0)
        };
        let (s, c) = sin_cos_point(x);
        let (ls, lc) = (x.sin(), x.cos());
        let tol = |v: f64| (v.next_up().next_up(), v.next_down().next_down());
        let (su, sd) = tol(ls);
        let (cu, cd) = tol(lc);
        assert!(s.lo <= su && s.hi >= sd, "sin({x}) = {ls} not in {s:?}");
        assert!(c.lo <= cu && c.hi >= cd, "cos({x}) = {lc} not in {c:?}");
        if x.abs() <= 7.0 {
            worst_width = worst_width.max(s.width()).max(c.width());
        }
    }
    // Point enclosures are a few ulp of 1 wide.
    eprintln!("worst point width {worst_width:e}");
    assert!(worst_width < 2e-15, "worst width {worst_width}");
}

/// Exact Taylor sums of sin and cos at the rational `x` (|x| ≤ 4) with 40 terms, and a
/// bound of both Lagrange remainders, `|x|^80/80! + |x|^81/81!` (below 10⁻⁷⁰).
fn exact_sin_cos(x: &Q) -> (Q, Q, Q) {
    let mut s = Q::from_integer(0.into());
    let mut c = Q::from_integer(0.into());
    let mut term = Q::from_integer(1.into()); // x^n / n!
    let mut term80 = Q::from_integer(0.into());
    for n in 0..82u32 {
        if n > 0 {
            term = term * x / Q::from_integer(n.into());
        }
        if n == 80 {
            term80 = term.clone();
        }
        let sign = if (n / 2) % 2 == 0 { 1 } else { -1 };
        if n % 2 == 1 && n < 81 {
            s += &term * Q::from_integer(sign.into());
        } else if n % 2 == 0 && n < 80 {
            c += &term * Q::from_integer(sign.into());
        }
    }
    (s, c, term.abs() + term80.abs())
}

#[test]
fn sin_cos_points_contain_the_exact_value() {
    let mut rng = Rng(5);
    let mut xs: Vec<f64> = vec![
        0.0,
        1e-300,
        1e-8,
        0.5,
        1.0,
        std::f64::consts::FRAC_PI_2,
        3.0,
        3.99,
    ];
    for _ in 0..30 {
        xs.push(rng.uniform(-4.0, 4.0));
    }
    for &x in &xs {
        let (s, c) = sin_cos_point(x);
        let (es, ec, err) = exact_sin_cos(&q(x));
        assert!(
            q(s.lo) <= &es - &err && &es + &err <= q(s.hi),
            "sin at {x}: {s:?}"
        );
        assert!(
            q(c.lo) <= &ec - &err && &ec + &err <= q(c.hi),
            "cos at {x}: {c:?}"
        );
    }
}

#[test]
fn sin_cos_ranges_contain_samples_and_are_tight() {
    let mut rng = Rng(9);
    for _ in 0..3000 {
        let a = rng.uniform(-8.0, 8.0);
        let w = rng.uniform(0.0, 4.0) * rng.uniform(0.0, 1.0);
        let x = Interval::new(a, a + w);
        let (s, c) = (x.sin(), x.cos());
        assert_eq!(x.sin_cos(), (s, c));
        let (mut smin, mut smax, mut cmin, mut cmax) = (2.0f64, -2.0f64, 2.0f64, -2.0f64);
        for k in 0..=200 {
            let t = (x.lo + (x.hi - x.lo) * k as f64 / 200.0).min(x.hi);
            let (st, ct) = (t.sin(), t.cos());
            assert!(s.lo <= st + 1e-15 && st - 1e-15 <= s.hi, "sin {t} ∉ {s:?}");
            assert!(c.lo <= ct + 1e-15 && ct - 1e-15 <= c.hi, "cos {t} ∉ {c:?}");
            smin = smin.min(st);
            smax = smax.max(st);
            cmin = cmin.min(ct);
            cmax = cmax.max(ct);
        }
        // Tight: within the sampling error (derivative ≤ 1 × step/2) of the true range.
        let slack = w / 400.0 + 1e-14;
        assert!(
            s.lo >= smin - slack && s.hi <= smax + slack,
            "sin {x:?}: {s:?}"
        );
        assert!(
            c.lo >= cmin - slack && c.hi <= cmax + slack,
            "cos {x:?}: {c:?}"
        );
    }
    assert_eq!(Interval::new(0.0, 7.0).sin(), Interval::new(-1.0, 1.0));
    let around_max = Interval::new(1.5, 1.6).sin();
    assert_eq!(around_max.hi, 1.0);
}

#[test]
fn duals_give_gradient_and_hessian() {
    // g(x) = x0² x1 + sin(x2) x0
    let g = |x: [Dual<Dual<f64>>; 3]| x[0] * x[0] * x[1] + x[2].sin() * x[0];
    let p = [0.3, -1.2, 0.7];
    let r = g(Dual::variables2(&p));
    let (x0, x1, x2) = (p[0], p[1], p[2]);
    assert!((r.v.v - (x0 * x0 * x1 + x2.sin() * x0)).abs() < 1e-15);
    let grad = [2.0 * x0 * x1 + x2.sin(), x0 * x0, x2.cos() * x0];
    let hess = [
        [2.0 * x1, 2.0 * x0, x2.cos()],
        [2.0 * x0, 0.0, 0.0],
        [x2.cos(), 0.0, -x2.sin() * x0],
    ];
    for j in 0..3 {
        assert!((r.v.d[j] - grad[j]).abs() < 1e-14);
        assert!((r.d[j].v - grad[j]).abs() < 1e-14);
        for k in 0..3 {
            assert!((r.d[j].d[k] - hess[j][k]).abs() < 1e-14, "H[{j}][{k}]");
        }
    }
    // The interval version encloses the f64 one.
    let pi = [
        Interval::point(p[0]),
        Interval::point(p[1]),
        Interval::point(p[2]),
    ];
    let gi = |x: [Dual<Dual<Interval>>; 3]| x[0] * x[0] * x[1] + x[2].sin() * x[0];
    let ri = gi(Dual::variables2(&pi));
    assert!(ri.v.v.contains(r.v.v));
    for j in 0..3 {
        for k in 0..3 {
            assert!(ri.d[j].d[k].width() < 1e-14);
            let t = hess[j][k];
            assert!(ri.d[j].d[k].lo <= t + 1e-15 && t - 1e-15 <= ri.d[j].d[k].hi);
        }
    }
}

#[test]
fn branchless_up_and_down_are_next_up_and_next_down() {
    let mut special = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        f64::from_bits(1),
        -f64::from_bits(1),
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0,
        -1.0,
        f64::EPSILON,
    ];
    let mut rng = Rng(77);
    for _ in 0..100_000 {
        // random bit patterns (every exponent) and ordinary numbers
        let bits = ((rng.uniform(0.0, 1.0) * 2f64.powi(32)) as u64) << 32
            | (rng.uniform(0.0, 1.0) * 2f64.powi(32)) as u64;
        special.push(f64::from_bits(bits));
        special.push(rng.uniform(-10.0, 10.0));
    }
    for x in special {
        if x.is_nan() {
            assert!(up(x).is_nan() && down(x).is_nan());
            continue;
        }
        assert_eq!(up(x).to_bits(), x.next_up().to_bits(), "up({x:e})");
        assert_eq!(down(x).to_bits(), x.next_down().to_bits(), "down({x:e})");
    }
}

/// `P x` in midpoint-radius form contains the exact product at points of the boxes (exact
/// rationals), for ordinary, huge, tiny and mixed-sign data, and is about as tight as the
/// end-point form.
#[test]
fn point_matrix_products_enclose_the_exact_product() {
    let mut rng = Rng(91);
    for trial in 0..3000 {
        let n = 1 + (trial % 16);
        let scale_p = 10f64.powi((rng.uniform(-300.0, 300.0)) as i32);
        let scale_x = 10f64.powi((rng.uniform(-300.0, 300.0)) as i32);
        let (scale_p, scale_x) = if trial % 3 == 0 {
            (1.0, 1.0)
        } else {
            (scale_p, scale_x)
        };
        let p: Vec<f64> = (0..n * n)
            .map(|k| {
                if k % 7 == 3 {
                    0.0
                } else {
                    rng.uniform(-1.0, 1.0) * scale_p
                }
            })
            .collect();
        let xs: Vec<Interval> = (0..n)
            .map(|k| {
                let m = rng.uniform(-1.0, 1.0) * scale_x;
                let w = if k % 4 == 0 {
                    0.0
                } else {
                    m.abs() * 10f64.powf(rng.uniform(-16.0, 0.0))
                };
                Interval::new(m - w, m + w)
            })
            .collect();
        let pm = PointMatrix::new(n, &p);
        let mut out = vec![Interval::point(0.0); n];
        // every other column only, then all
        let cols: Vec<usize> = (0..n).filter(|k| k % 2 == 0).collect();
        pm.mul_cols_into(&cols, &xs, &mut out);
        let mut all = vec![Interval::point(0.0); n];
        pm.mul_into(&xs, &mut all);
        for _ in 0..3 {
            let pt: Vec<f64> = xs
                .iter()
                .map(|x| {
                    let t = rng.uniform(0.0, 1.0);
                    (x.lo + t * (x.hi - x.lo)).clamp(x.lo, x.hi)
                })
                .collect();
            let ends: Vec<f64> = xs
                .iter()
                .map(|x| {
                    if rng.uniform(0.0, 1.0) < 0.5 {
                        x.lo
                    } else {
                        x.hi
                    }
                })
                .collect();
            for point in [&pt, &ends] {
                for i in 0..n {
                    let exact_all =
                        (0..n).fold(q(0.0), |acc, k| acc + q(p[i * n + k]) * q(point[k]));
                    let exact_cols = cols
                        .iter()
                        .fold(q(0.0), |acc, &k| acc + q(p[i * n + k]) * q(point[k]));
                    if all[i].lo.is_finite() {
                        assert!(holds(&all[i], &exact_all), "row {i} of {n}: {:?}", all[i]);
                    }
                    if out[i].lo.is_finite() {
                        assert!(holds(&out[i], &exact_cols), "cols row {i} of {n}");
                    }
                }
            }
        }
        // tightness: within a few ulps of the end-point form (ordinary magnitudes)
        if trial % 3 == 0 {
            for i in 0..n {
                let mut ep = Interval::point(0.0);
                for k in 0..n {
                    ep = ep + xs[k].mul_f64(p[i * n + k]);
                }
                let slack = 1e-13 * (1.0 + ep.mag());
                assert!(
                    all[i].lo >= ep.lo - slack && all[i].hi <= ep.hi + slack,
                    "{:?} vs {ep:?}",
                    all[i]
                );
            }
        }
    }
    // a non-finite entry gives the whole line, never a wrong finite enclosure
    let pm = PointMatrix::new(2, &[1.0, 2.0, 3.0, 4.0]);
    let mut out = [Interval::point(0.0); 2];
    pm.mul_into(&[Interval::ENTIRE, Interval::point(1.0)], &mut out);
    assert_eq!(out, [Interval::ENTIRE; 2]);
    let pm = PointMatrix::new(2, &[f64::MAX, f64::MAX, 1.0, 1.0]);
    pm.mul_into(
        &[Interval::point(f64::MAX), Interval::point(f64::MAX)],
        &mut out,
    );
    assert_eq!(out[0], Interval::ENTIRE);
}

/// A matrix known up to a radius: the products enclose `M x` for every `M` in `P ± R`
/// (exact rationals, at the end points of the boxes and with `M` at corners of the ball), the
/// transposed constructor is the same matrix set, and a radius only widens.
#[test]
fn point_matrix_with_radius_encloses_every_matrix_in_the_ball() {
    let mut rng = Rng(97);
    for trial in 0..600 {
        let n = 1 + trial % 20;
        let p: Vec<f64> = (0..n * n).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let rad: Vec<f64> = (0..n * n)
            .map(|k| match k % 3 {
                0 => 0.0,
                1 => p[k].abs() * 10f64.powf(rng.uniform(-16.0, -3.0)),
                _ => 10f64.powf(rng.uniform(-300.0, -1.0)),
            })
            .collect();
        let xs: Vec<Interval> = (0..n)
            .map(|_| {
                let m = rng.uniform(-2.0, 2.0);
                let w = 10f64.powf(rng.uniform(-12.0, 0.0));
                Interval::new(m - w, m + w)
            })
            .collect();
        let pm = PointMatrix::with_radius(n, &p, &rad);
        let mut out = vec![Interval::point(0.0); n];
        pm.mul_into(&xs, &mut out);
        // the transposed storage of the transposes: the same set
        let pt: Vec<f64> = (0..n * n).map(|k| p[(k % n) * n + k / n]).collect();
        let rt: Vec<f64> = (0..n * n).map(|k| rad[(k % n) * n + k / n]).collect();
        let pm2 = PointMatrix::with_radius_transposed(n, pt, rt);
        let mut out2 = vec![Interval::point(0.0); n];
        pm2.mul_into(&xs, &mut out2);
        assert_eq!(out, out2);
        let mut plain = vec![Interval::point(0.0); n];
        PointMatrix::new(n, &p).mul_into(&xs, &mut plain);
        for i in 0..n {
            assert!(out[i].lo <= plain[i].lo && plain[i].hi <= out[i].hi);
        }
        for _ in 0..3 {
            let signs: Vec<f64> = (0..n * n)
                .map(|_| {
                    if rng.uniform(0.0, 1.0) < 0.5 {
                        -1.0
                    } else {
                        1.0
                    }
                })
                .collect();
            let point: Vec<f64> = xs
                .iter()
                .map(|x| {
                    if rng.uniform(0.0, 1.0) < 0.5 {
                        x.lo
                    } else {
                        x.hi
                    }
                })
                .collect();
            for i in 0..n {
                let exact = (0..n).fold(q(0.0), |acc, k| {
                    let m = q(p[i * n + k]) + q(signs[i * n + k]) * q(rad[i * n + k]);
                    acc + m * q(point[k])
                });
                assert!(holds(&out[i], &exact), "row {i} of {n}: {:?}", out[i]);
            }
        }
    }
}
