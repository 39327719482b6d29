#![allow(clippy::needless_range_loop)] // index loops read like the sums

use super::*;
use crate::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
use crate::model::{Gains, ParamBox};
use nalgebra::Matrix3;
use proptest::prelude::*;

/// The E0 invariant ellipsoid of a box (un-backed-off SDP solution): `(P, α)`.
/// The objective is `|e2|`: the E0 ellipsoid of least radius is so thin in `e1` that the
/// nonlinear push `k2 v e2²` on `e1` breaks it on the true dynamics already at `M_σ = 0.005`
/// (the verifier finds counterexamples), while the one of least `|e2|` extent survives to
/// `M_σ = 0.02` (measured by an exploration over M_σ ∈ {1e-4 … 0.05}, scales and α).
pub(crate) fn e0_ellipsoid(pbox: &ParamBox) -> (Matrix3<f64>, f64) {
    let gains = Gains::PAPER;
    let verts = crate::embedding::e0_vertices(&gains, pbox);
    match search(&verts, pbox.delta(), Objective::component(1), 24).unwrap() {
        EllipsoidSearch::Found(s) => (s.p, s.alpha),
        other => panic!("no E0 ellipsoid: {other:?}"),
    }
}

fn sym_vec(p: &Matrix3<f64>, scale: f64) -> Vec<f64> {
    let mut v = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            // exactly symmetric
            v[i * 3 + j] = 0.5 * (p[(i, j)] + p[(j, i)]) * scale;
        }
    }
    v
}

fn quad_candidate(pbox: ParamBox, scale: f64, alpha_factor: f64, gamma_b: f64) -> ShellCandidate {
    let (p, alpha) = e0_ellipsoid(&pbox);
    ShellCandidate {
        basis: Basis::Quadratic,
        p: sym_vec(&p, scale),
        alpha: alpha * alpha_factor,
        gamma_b,
        gains: Gains::PAPER,
        pbox,
    }
}

/// The quadratic `eᵀPe` written in the quartic basis, plus `eps·Σ (quadratic monomials)²`.
pub(crate) fn quartic_from_quadratic(p3: &[f64], eps: f64) -> Vec<f64> {
    let n = 10;
    let mut p = vec![0.0; n * n];
    for i in 0..3 {
        for j in 0..3 {
            p[(i + 1) * n + (j + 1)] = p3[i * 3 + j];
        }
    }
    for k in 4..n {
        p[k * n + k] = eps;
    }
    p
}

/// The quadratic `eᵀPe` written in the sextic basis, plus `eps·Σ (quadratic monomials)²` and
/// `eps²·Σ (cubic monomials)²`: every block of the shifted `Q` is then nonzero.
fn sextic_from_quadratic(p3: &[f64], eps: f64) -> Vec<f64> {
    let n = 20;
    let q = quartic_from_quadratic(p3, eps);
    let mut p = vec![0.0; n * n];
    for i in 0..10 {
        for j in 0..10 {
            p[i * n + j] = q[i * 10 + j];
        }
    }
    for k in 10..n {
        p[k * n + k] = eps * eps;
    }
    p
}

fn straight(m_v: f64, m_sigma: f64) -> ParamBox {
    ParamBox::new(m_v, m_v, 0.0, m_sigma).unwrap()
}

fn check_counterexample(cand: &ShellCandidate, c: &Counterexample) {
    let (psi, _) = cand.psi_max_corner(&c.e);
    assert!(psi > 0.0, "counterexample ψ = {psi} is not a violation");
    assert!(cand.psi(&c.theta, &c.e) > 0.0);
    let v = cand.v(&c.e);
    assert!(
        v >= 1.0 - 1e-12 && v <= cand.gamma_b + 1e-12,
        "V = {v} not in shell"
    );
    assert!(c.psi.lo > 0.0 && c.psi.contains(cand.psi(&c.theta, &c.e)));
    if cand.basis == Basis::Quadratic {
        // independently of the basis code: ψ = 2 eᵀP F_model + α (eᵀPe − 1)
        let p = Matrix3::from_row_slice(&cand.p);
        let e = nalgebra::Vector3::new(c.e[0], c.e[1], c.e[2]);
        let f = crate::model::error_rhs(&cand.gains, &c.theta, &e);
        let v = e.dot(&(p * e));
        let psi = 2.0 * e.dot(&(p * f)) + cand.alpha * (v - 1.0);
        assert!(psi > 0.0, "model-based ψ = {psi}");
    }
}

fn lambda_min(p: &[f64]) -> f64 {
    Matrix3::from_row_slice(p).symmetric_eigenvalues().min()
}

#[test]
fn e0_quadratic_on_a_small_straight_box_is_proven_and_its_radius_matches() {
    let pbox = straight(0.6, 0.02);
    let cand = quad_candidate(pbox, 1.0 / 1.1, 0.5, 1.2);
    let rep = verify_shell(&cand, &BnbOptions::default()).unwrap();
    eprintln!(
        "small box: {} cells {} (proven {}, out {}, in {}), region {:?} ({} face cells), margin {:e}, sampled max {:e}, {:.3} s",
        rep.verdict.name(),
        rep.cells,
        rep.proven_cells,
        rep.outside_cells,
        rep.inside_cells,
        rep.region,
        rep.region_cells,
        rep.margin,
        rep.sampled_max,
        rep.time_s
    );
    assert_eq!(rep.verdict, Verdict::Proven);
    assert!(rep.margin <= 0.0);
    let r = rep.region.unwrap();
    let b = sublevel_bounds(cand.basis, &cand.p, &r, 1.0, 1e-3, 1_000_000);
    let exact_radius = 1.0 / lambda_min(&cand.p).sqrt();
    let pinv = Matrix3::from_row_slice(&cand.p).try_inverse().unwrap();
    eprintln!(
        "radius {} (exact {exact_radius}), components {:?}, cells {}",
        b.radius, b.component_bounds, b.cells
    );
    assert!(b.converged);
    assert!(b.radius >= exact_radius * (1.0 - 1e-9));
    assert!(b.radius <= exact_radius * (1.0 + 2e-3));
    for i in 0..3 {
        let exact = pinv[(i, i)].sqrt();
        assert!(
            b.component_bounds[i] >= exact * (1.0 - 1e-9),
            "component {i}"
        );
        assert!(
            b.component_bounds[i] <= exact * (1.0 + 2e-3),
            "component {i}"
        );
    }
}

#[test]
fn alpha_too_large_or_p_too_large_gives_a_real_counterexample() {
    let pbox = straight(0.6, 0.02);
    for (scale, alpha_factor) in [(1.0 / 1.1, 30.0), (4.0, 1.0)] {
        let cand = quad_candidate(pbox, scale, alpha_factor, 1.2);
        let rep = verify_shell(&cand, &BnbOptions::default()).unwrap();
        eprintln!(
            "scale {scale}, α×{alpha_factor}: {} after {} cells, {:.3} s",
            rep.verdict.name(),
            rep.cells,
            rep.time_s
        );
        match &rep.verdict {
            Verdict::Counterexample(c) => {
                check_counterexample(&cand, c);
                assert_eq!(&rep.counterexamples[0], c);
                for c in &rep.counterexamples {
                    check_counterexample(&cand, c);
                }
            }
            v => panic!("expected a counterexample, got {v:?}"),
        }
    }
}

#[test]
fn iv_box_is_never_proven() {
    // The robot spins away on IV's box: no candidate may be proven there.
    let iv = straight(0.6, 1.0);
    let (p_iv, a_iv) = e0_ellipsoid(&iv);
    let (p_small, a_small) = e0_ellipsoid(&straight(0.6, 0.05));
    let opts = BnbOptions {
        max_cells: 100_000,
        ..BnbOptions::default()
    };
    let mut tried = 0;
    for (p, a) in [(p_iv, a_iv), (p_small, a_small)] {
        for scale in [1.0, 1.0 / 1.1, 1.0 / 2.0, 1.0 / 10.0] {
            for alpha in [a * 0.1, a] {
                for gamma_b in [1.05, 2.0] {
                    let cand = ShellCandidate {
                        basis: Basis::Quadratic,
                        p: sym_vec(&p, scale),
                        alpha,
                        gamma_b,
                        gains: Gains::PAPER,
                        pbox: iv,
                    };
                    let rep = verify_shell(&cand, &opts).unwrap();
                    eprintln!(
                        "IV: scale {scale:.3} α {alpha:.4} γ_b {gamma_b}: {} ({} cells, region {:?})",
                        rep.verdict.name(),
                        rep.cells,
                        rep.region
                    );
                    assert_ne!(rep.verdict, Verdict::Proven, "IV proven by {cand:?}");
                    if let Verdict::Counterexample(c) = &rep.verdict {
                        check_counterexample(&cand, c);
                    }
                    tried += 1;
                }
            }
        }
    }
    assert_eq!(tried, 32);
}

#[test]
fn corners_bound_psi_over_the_whole_box() {
    let pbox = ParamBox::new(0.2, 0.9, 0.4, 0.3).unwrap();
    let cand = ShellCandidate {
        basis: Basis::Trig,
        p: {
            let n = 7;
            let mut p = vec![0.0; n * n];
            for i in 0..n {
                p[i * n + i] = 1.0 + i as f64;
            }
            p[n + 3] = 0.3;
            p[3 * n + 1] = 0.3;
            p
        },
        alpha: 0.2,
        gamma_b: 1.3,
        gains: Gains::PAPER,
        pbox,
    };
    let mut rng = 12345u64;
    let mut u = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..2000 {
        let e = [u() - 0.5, u() - 0.5, 4.0 * u() - 2.0];
        let th = Theta {
            v_ref: 0.2 + 0.7 * u(),
            omega_ref: 0.8 * u() - 0.4,
            sigma: 0.6 * u() - 0.3,
        };
        let (corner_max, _) = cand.psi_max_corner(&e);
        assert!(cand.psi(&th, &e) <= corner_max + 1e-12);
    }
}

#[test]
fn the_linear_part_bounds_v_from_below() {
    let cand = quad_candidate(straight(0.6, 0.02), 1.0 / 1.1, 0.5, 1.2);
    let quartic = quartic_from_quadratic(&cand.p, 1e-3);
    for (basis, p) in [
        (Basis::Quadratic, cand.p.clone()),
        (Basis::Quartic, quartic),
    ] {
        let r = lin_bound_region(basis, &p, 1.2).expect("a t > 0");
        // the cube contains the ray-marched region and V > γ_b on its faces
        let (ray, _) = find_region(basis, &p, 1.2);
        let ray = ray.unwrap();
        for a in 0..3 {
            assert!(r[a] >= ray[a] / 1.5, "{a}: {r:?} vs {ray:?}");
        }
        let (faces, _) = prove_faces(basis, &p, &r, 1.2, 2_000_000);
        assert!(faces.is_ok());
        // and the shell proof holds on the bigger box too
        let c = ShellCandidate {
            basis,
            p: p.clone(),
            ..cand.clone()
        };
        let rep = verify_shell_in_region(&c, &r, &BnbOptions::default()).unwrap();
        eprintln!(
            "lin region {r:?}: {} cells {}",
            rep.verdict.name(),
            rep.cells
        );
        assert_eq!(rep.verdict, Verdict::Proven);
    }
    assert_eq!(lin_bound_region(Basis::Trig, &vec![1.0; 49], 1.2), None);
}

#[test]
fn a_small_budget_is_inconclusive_never_proven() {
    let cand = quad_candidate(straight(0.6, 0.02), 1.0 / 1.1, 0.5, 1.2);
    for max_cells in [0, 1, 100, 5000] {
        let opts = BnbOptions {
            max_cells,
            ..BnbOptions::default()
        };
        let rep = verify_shell(&cand, &opts).unwrap();
        assert!(
            matches!(rep.verdict, Verdict::Inconclusive(_)),
            "{max_cells}"
        );
        assert!(rep.cells <= max_cells);
    }
}

/// Everything but the wall-clock time.
fn report_key(r: &ShellReport) -> String {
    let mut r = r.clone();
    r.time_s = 0.0;
    format!("{r:?}")
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    // a proof, a refutation (several counterexamples of one generation) and a spent budget
    let proven = quad_candidate(straight(0.6, 0.02), 1.0 / 1.1, 0.5, 1.2);
    let refuted = quad_candidate(straight(0.6, 0.02), 1.0 / 1.1, 30.0, 1.2);
    let cases = [
        (proven.clone(), BnbOptions::default()),
        (refuted, BnbOptions::default()),
        (
            proven,
            BnbOptions {
                max_cells: 3000,
                ..BnbOptions::default()
            },
        ),
    ];
    for (k, (cand, opts)) in cases.iter().enumerate() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| verify_shell(cand, opts).unwrap())
        };
        let one = run(1);
        assert_eq!(
            one.verdict.name(),
            ["proven", "counterexample", "inconclusive"][k]
        );
        if k != 1 {
            assert!(one.cells > 1000, "many parallel batches");
        }
        for threads in [2, 4] {
            assert_eq!(
                report_key(&one),
                report_key(&run(threads)),
                "{threads} threads"
            );
        }
    }
}

/// A thin shell (one entry of P made huge: `{1 ≤ V ≤ γ_b}` is a slab of width ~1e-6 in e2)
/// whose cells' centres do not land in it: the probes refute it within a few generations
/// with a rigorously checked point; without them the same budget is spent in vain. Probes
/// never change a proof.
#[test]
fn probes_refute_a_thin_shell_at_once_and_never_change_a_proof() {
    let base = quad_candidate(straight(0.6, 0.02), 1.0 / 1.1, 0.5, 1.2);
    let mut thin = base.clone();
    thin.p[4] *= 1e10;
    let r = find_region(base.basis, &base.p, base.gamma_b).0.unwrap();
    let opts = BnbOptions {
        max_cells: 200_000,
        ..BnbOptions::default()
    };
    let rep = verify_shell_in_region(&thin, &r, &opts).unwrap();
    let Verdict::Counterexample(c) = &rep.verdict else {
        panic!("expected a counterexample, got {:?}", rep.verdict)
    };
    eprintln!("thin shell refuted after {} cells at {:?}", rep.cells, c.e);
    assert!(rep.cells < 2_000, "{} cells", rep.cells);
    assert!(c.psi.lo > 0.0 && c.v.lo >= 1.0 && c.v.hi <= thin.gamma_b);
    assert!((0..3).all(|a| c.e[a].abs() <= r[a]));
    assert!(thin.psi(&c.theta, &c.e) > 0.0);
    let v = thin.v(&c.e);
    assert!((1.0..=thin.gamma_b).contains(&v), "V = {v}");
    let none = verify_shell_in_region(
        &thin,
        &r,
        &BnbOptions {
            probes_per_generation: 0,
            ..opts
        },
    )
    .unwrap();
    assert!(none.cells > rep.cells, "{} vs {}", none.cells, rep.cells);
    // a true claim: the same report with and without probes
    let with = verify_shell(&base, &BnbOptions::default()).unwrap();
    let without = verify_shell(
        &base,
        &BnbOptions {
            probes_per_generation: 0,
            ..BnbOptions::default()
        },
    )
    .unwrap();
    assert_eq!(with.verdict, Verdict::Proven);
    assert_eq!(report_key(&with), report_key(&without));
}

#[test]
fn quartic_and_trig_candidates_are_handled() {
    // The E0 quadratic written in the quartic basis (plus a small quartic term) and a trig
    // candidate with the same quadratic part in (e1, e2, sin e3).
    let pbox = straight(0.6, 0.02);
    let base = quad_candidate(pbox, 1.0 / 1.1, 0.5, 1.2);
    let quartic = ShellCandidate {
        basis: Basis::Quartic,
        p: quartic_from_quadratic(&base.p, 1e-3),
        ..base.clone()
    };
    let rep = verify_shell(&quartic, &BnbOptions::default()).unwrap();
    eprintln!(
        "quartic: {} cells {}, margin {:e}, sampled max {:e}, region {:?}, {:.3} s",
        rep.verdict.name(),
        rep.cells,
        rep.margin,
        rep.sampled_max,
        rep.region,
        rep.time_s
    );
    assert_eq!(rep.verdict, Verdict::Proven);
    let r = rep.region.unwrap();
    let b = sublevel_bounds(quartic.basis, &quartic.p, &r, 1.0, 1e-3, 1_000_000);
    assert!(b.converged);
    dense_check(&quartic, &r, Some(&b));
    // trig: V is periodic in e3; the region must still be found. Some scalings are proven.
    let mut proven = 0;
    for scale in [1.0, 1.0 / 1.5, 1.0 / 2.0, 1.0 / 3.0] {
        let mut pt = vec![0.0; 49];
        for i in 0..3 {
            for j in 0..3 {
                pt[(i + 1) * 7 + (j + 1)] = base.p[i * 3 + j] * scale;
            }
        }
        let trig = ShellCandidate {
            basis: Basis::Trig,
            p: pt,
            ..base.clone()
        };
        let rep = verify_shell(&trig, &BnbOptions::default()).unwrap();
        eprintln!(
            "trig ×{scale:.3}: {} cells {}, margin {:e}, sampled max {:e}, region {:?}, {:.3} s",
            rep.verdict.name(),
            rep.cells,
            rep.margin,
            rep.sampled_max,
            rep.region,
            rep.time_s
        );
        let r = rep.region.expect("a region for the trig basis");
        assert!(r[2] < std::f64::consts::PI);
        match &rep.verdict {
            Verdict::Proven => {
                proven += 1;
                let b = sublevel_bounds(trig.basis, &trig.p, &r, 1.0, 1e-3, 1_000_000);
                dense_check(&trig, &r, Some(&b));
            }
            Verdict::Counterexample(c) => check_counterexample(&trig, c),
            v => panic!("trig inconclusive: {v:?}"),
        }
    }
    assert!(proven >= 1);
}

#[test]
fn sextic_candidates_are_handled() {
    // The E0 quadratic written in the sextic basis, plus small squares of the quadratic and
    // the cubic monomials: the verifier proves it, its bounds hold on dense samples, and a
    // cubic block large enough to make V steep is refuted by a real point or still proven
    // (never a false claim: dense_check on every proof).
    let pbox = straight(0.6, 0.02);
    let base = quad_candidate(pbox, 1.0 / 1.1, 0.5, 1.2);
    let q = quartic_from_quadratic(&base.p, 1e-3);
    for cubic in [1e-3, 10.0, 1e3] {
        let n = Basis::Sextic.dim();
        let mut p = vec![0.0; n * n];
        for i in 0..10 {
            p[i * n..i * n + 10].copy_from_slice(&q[i * 10..(i + 1) * 10]);
        }
        for k in 10..n {
            p[k * n + k] = cubic;
        }
        let sextic = ShellCandidate {
            basis: Basis::Sextic,
            p,
            ..base.clone()
        };
        let rep = verify_shell(&sextic, &BnbOptions::default()).unwrap();
        eprintln!(
            "sextic (cubic {cubic:e}): {} cells {}, margin {:e}, region {:?}, {:.3} s",
            rep.verdict.name(),
            rep.cells,
            rep.margin,
            rep.region,
            rep.time_s
        );
        let r = rep.region.expect("a region");
        match &rep.verdict {
            Verdict::Proven => {
                let b = sublevel_bounds(sextic.basis, &sextic.p, &r, 1.0, 1e-3, 1_000_000);
                assert!(b.converged);
                dense_check(&sextic, &r, Some(&b));
            }
            Verdict::Counterexample(c) => check_counterexample(&sextic, c),
            v => panic!("sextic inconclusive: {v:?}"),
        }
        if cubic == 1e-3 {
            assert_eq!(rep.verdict, Verdict::Proven);
        }
    }
}

/// Samples points of the shell (by bisection along rays from 0 to levels in [1, γ_b]) and
/// checks ψ ≤ 1e-9 at all 8 corners; with `bounds`, also that points of {V ≤ 1} respect them.
fn dense_check(cand: &ShellCandidate, r: &[f64; 3], bounds: Option<&SublevelBounds>) {
    let mut rng = 99u64;
    let mut u = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    let mut tries = 0;
    while checked < 10_000 && tries < 100_000 {
        tries += 1;
        let d = [2.0 * u() - 1.0, 2.0 * u() - 1.0, 2.0 * u() - 1.0];
        let dir = [d[0] * r[0], d[1] * r[1], d[2] * r[2]];
        let level = 1.0 + (cand.gamma_b - 1.0) * u();
        // bisect t in [0, 1] on V(t·dir) = level, if V(dir) > level
        let at = |t: f64| [t * dir[0], t * dir[1], t * dir[2]];
        if cand.v(&at(1.0)) <= level {
            continue;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if cand.v(&at(m)) > level {
                hi = m;
            } else {
                lo = m;
            }
        }
        let e = at(lo);
        let v = cand.v(&e);
        if !(1.0..=cand.gamma_b).contains(&v) {
            continue;
        }
        let (psi, th) = cand.psi_max_corner(&e);
        assert!(
            psi <= 1e-9,
            "sampled violation ψ = {psi} at e = {e:?}, θ = {th:?}"
        );
        if let Some(b) = bounds {
            // a point just inside {V ≤ 1} along the same ray
            let e1 = at(lo / v.sqrt());
            if cand.v(&e1) <= 1.0 {
                let n = (e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]).sqrt();
                assert!(n <= b.radius);
                for i in 0..3 {
                    assert!(e1[i].abs() <= b.component_bounds[i]);
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 1000, "only {checked} shell points sampled");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]
    #[test]
    fn proven_means_no_sampled_violation(
        m_v in 0.5f64..0.7,
        m_omega in 0.0f64..0.05,
        m_sigma in 0.001f64..0.03,
        scale in 0.6f64..1.1,
        alpha_factor in 0.1f64..1.0,
        gamma_b in 1.05f64..1.5,
        basis in 0usize..3,
    ) {
        let pbox = ParamBox::new(0.9 * m_v, m_v, m_omega, m_sigma).unwrap();
        let (p, a) = e0_ellipsoid(&straight(0.6, 0.02));
        let p3 = sym_vec(&p, scale);
        // the quartic and the sextic take the shifted evaluation (eval::VEval::shifted)
        let (basis, p) = match basis {
            0 => (Basis::Quadratic, p3),
            1 => (Basis::Quartic, quartic_from_quadratic(&p3, 1e-3)),
            _ => (Basis::Sextic, sextic_from_quadratic(&p3, 1e-3)),
        };
        let cand = ShellCandidate {
            basis,
            p,
            alpha: a * alpha_factor,
            gamma_b,
            gains: Gains::PAPER,
            pbox,
        };
        let opts = BnbOptions { max_cells: 3_000_000, ..BnbOptions::default() };
        let rep = verify_shell(&cand, &opts).unwrap();
        eprintln!("proptest case: {} ({} cells)", rep.verdict.name(), rep.cells);
        match &rep.verdict {
            Verdict::Proven => dense_check(&cand, &rep.region.unwrap(), None),
            Verdict::Counterexample(c) => check_counterexample(&cand, c),
            Verdict::Inconclusive(_) => {}
        }
    }
}

/// The committed (18)-box certificates — the sextic at M_σ = 0.05 and the quartic at 0.04838,
/// the two largest proofs, both through the shifted evaluation — show no violation of
/// `ψ ≤ 0` at 10,000 shell points sampled on their stated regions (sampling is no proof; a
/// sampled violation of a proven claim would be a bug of the verifier).
#[test]
fn committed_18_box_certificates_have_no_sampled_violation() {
    use crate::certificate::format::CertificateFile;
    for file in [
        "shell-sextic-paper-box-msigma0.05.json",
        "shell-quartic-paper-box-msigma0.04838.json",
    ] {
        let path = format!("{}/certificates/{file}", env!("CARGO_MANIFEST_DIR"));
        let f = CertificateFile::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let c = &f.certificates[0];
        let cand = ShellCandidate::from_certificate(c).unwrap();
        let sc = c.shell_claims().unwrap();
        dense_check(&cand, &sc.region, None);
    }
}
