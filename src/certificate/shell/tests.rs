//! Tests of the search's pieces and of the driver's plan semantics.

use super::bound::{lin_bound, lin_t};
use super::continuation::{continue_in_m_sigma, shrink, LoopResult};
use super::sampler::{around_counterexample, band_samples, v_minimizer};
use super::seed::{prove, quadratic_seed};
use super::step::Limits;
use super::step_sdp::{solve_step, StepProblem, StepSdp};
use super::transform::{dilate, lift};
use super::*;
use crate::certificate::basis::{self, Basis, ShellCandidate};
use crate::certificate::bnb::{verify_shell, Verdict};
use crate::model::{Gains, ParamBox};

/// The committed E1 ellipsoid certificate on the straight 0.6 m/s line, M_σ = 0.05.
fn e1_seed() -> ShellCandidate {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/certificates/e1-both-straight-v0.6-msigma0.05.json"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let c = doc["certificates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["method"] == "ellipsoid")
        .unwrap();
    let mut p3 = [[0.0; 3]; 3];
    for (i, row) in p3.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = c["p"][i][j].as_f64().unwrap();
        }
    }
    let pbox = ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap();
    quadratic_seed(
        &p3,
        c["alpha"].as_f64().unwrap(),
        c["basin_gamma"].as_f64().unwrap(),
        &Gains::PAPER,
        &pbox,
    )
}

/// The default options with fewer rays (the tests' budget is [`COARSE_SOLVES`]).
fn coarse() -> SearchOptions {
    let mut o = SearchOptions::default();
    o.sampler.rays = 400;
    o.sampler.points_per_ray = 3;
    o
}

const COARSE_SOLVES: usize = 12;

fn limits(max_solves: usize) -> Limits {
    Limits {
        max_solves,
        deadline: None,
    }
}

/// The old raw continuation: steps from `h` down to `floor`, no observer.
fn walk_to(
    start: &Proven,
    target: f64,
    opts: &SearchOptions,
    (h, floor): (f64, f64),
    max: usize,
) -> LoopResult {
    continue_in_m_sigma(start, target, (h, floor), opts, &limits(max), &mut |_| {}).unwrap()
}

#[test]
fn a_dilated_v_is_v_of_the_scaled_error() {
    let q = lift(&e1_seed(), Basis::Quartic).unwrap();
    // a generic quartic: every entry nonzero, so every degree pair is exercised
    let n = q.basis.dim();
    let mut c = q.clone();
    for i in 0..n {
        for j in 0..n {
            c.p[i * n + j] += 0.01 * (1.0 + ((i + j) % 3) as f64) + if i == j { 1.0 } else { 0.0 };
        }
    }
    let lam = 1.37;
    let d = dilate(&c, lam).unwrap();
    for e in [[0.1, -0.05, 0.3], [-0.2, 0.07, -0.4], [0.0, 0.0, 0.0]] {
        let s = [e[0] / lam, e[1] / lam, e[2] / lam];
        let (a, b) = (
            basis::v_value(d.basis, &d.p, &e),
            basis::v_value(c.basis, &c.p, &s),
        );
        assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
    }
    // the quadratic: P / λ²; no dilation of the trig basis
    let s = e1_seed();
    assert_eq!(dilate(&s, 2.0).unwrap().p[0], s.p[0] / 4.0);
    assert!(dilate(
        &ShellCandidate {
            basis: Basis::Trig,
            p: vec![0.0; 49],
            ..s.clone()
        },
        2.0
    )
    .is_none());
    assert!(dilate(&s, 0.0).is_none());
}

/// `V = (e − c)ᵀ Q (e − c) + v_min` written in the quartic basis (constant and linear
/// blocks only): its minimizer is `c`, its minimum `v_min`.
fn shifted_quadratic(c: [f64; 3], v_min: f64) -> ShellCandidate {
    let q = [[40.0, 3.0, 0.5], [3.0, 30.0, -1.0], [0.5, -1.0, 4.0]];
    let n = Basis::Quartic.dim();
    let mut p = vec![0.0; n * n];
    let qc: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|j| q[i][j] * c[j]).sum())
        .collect();
    p[0] = (0..3).map(|i| c[i] * qc[i]).sum::<f64>() + v_min;
    for i in 0..3 {
        p[i + 1] = -qc[i];
        p[(i + 1) * n] = -qc[i];
        for j in 0..3 {
            p[(i + 1) * n + j + 1] = q[i][j];
        }
    }
    ShellCandidate {
        basis: Basis::Quartic,
        p,
        alpha: 0.1,
        gamma_b: 1.2,
        gains: Gains::PAPER,
        pbox: ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
    }
}

#[test]
fn a_quartic_lifted_into_the_sextic_is_the_same_v() {
    let mut q = lift(&e1_seed(), Basis::Quartic).unwrap();
    for (k, x) in q.p.iter_mut().enumerate() {
        let (i, j) = (k / 10, k % 10);
        *x += 0.01 * (1.0 + ((i + j) % 4) as f64);
    }
    let s = lift(&q, Basis::Sextic).unwrap();
    assert_eq!(s.basis, Basis::Sextic);
    for e in [[0.1, -0.05, 0.3], [-0.2, 0.07, -0.4], [0.0, 0.0, 0.0]] {
        let (a, b) = (q.v(&e), s.v(&e));
        assert!((a - b).abs() <= 1e-14 * (1.0 + a.abs()), "{a} vs {b}");
    }
    // only quadratic -> richer and quartic -> sextic
    assert!(lift(&s, Basis::Quartic).is_err());
    assert!(lift(&q, Basis::Lifted).is_err());
    // the sextic dilates like a polynomial: the cubic entries by λ^(3 + deg)
    let d = dilate(&s, 2.0).unwrap();
    let e = [0.3, -0.1, 0.5];
    let half = [0.15, -0.05, 0.25];
    assert!((d.v(&e) - s.v(&half)).abs() <= 1e-13);
}

#[test]
fn the_minimizer_of_a_shifted_quadratic_is_its_centre() {
    let c = [-0.05, 0.03, 0.2];
    let x = v_minimizer(&shifted_quadratic(c, 0.4));
    for a in 0..3 {
        assert!((x[a] - c[a]).abs() < 1e-9, "{x:?} vs {c:?}");
    }
}

#[test]
fn rays_from_the_minimum_sample_a_band_that_misses_the_origin() {
    // V(0) = 1.25 > 1 − β: rays from 0 find no band; from the minimizer they do, and
    // every sample lies where it is said to
    let cand = shifted_quadratic([-0.15, 0.1, 0.3], 0.3);
    let mut opts = SearchOptions::default().sampler;
    opts.rays = 200;
    assert!(cand.v(&[0.0; 3]) > 1.0 - opts.beta);
    assert!(band_samples(&cand, &opts).shell.is_empty());
    let o = SamplerOptions {
        origin: RayOrigin::Minimizer,
        outer_guard_factors: vec![1.0, 1.2, 1.5],
        ..opts
    };
    let band = band_samples(&cand, &o);
    assert!((band.centre[0] + 0.15).abs() < 1e-9);
    assert!(band.shell.len() >= 3 * 200);
    let (lo, hi) = (1.0 - o.beta, cand.gamma_b * (1.0 + o.beta));
    for e in &band.shell {
        let v = cand.v(e);
        assert!(v >= lo - 1e-6 && v <= hi + 1e-6, "V = {v}");
    }
    for e in &band.inner {
        assert!(cand.v(e) <= lo + 1e-6);
    }
    assert_eq!(band.outer.len(), 3 * band.inner.len() / 2);
    for e in &band.outer {
        assert!(cand.v(e) >= hi - 1e-6);
    }
}

#[test]
fn the_points_around_a_counterexample_are_26_per_shell_inside_r() {
    let opts = SamplerOptions {
        cex_shells: 2,
        cex_spread: 0.1,
        ..SearchOptions::default().sampler
    };
    let r = [1.0, 2.0, 4.0];
    let e = [0.95, 0.0, -1.0];
    let pts = around_counterexample(&e, &r, &opts);
    assert_eq!(pts.len(), 52);
    assert!(!pts.contains(&e));
    // the first shell: offsets ±0.1 r (clamped to R at e1 = 1)
    assert!(pts.contains(&[0.85, -0.2, -1.4]));
    assert!(pts.contains(&[1.0, 0.2, -0.6]));
    assert!(pts.contains(&[0.75, 0.4, -1.8]));
    for p in &pts {
        for a in 0..3 {
            assert!(p[a].abs() <= r[a]);
        }
    }
}

#[test]
fn the_committed_e1_ellipsoid_is_a_proven_shell_candidate() {
    let seed = e1_seed();
    let p = prove(&seed, &coarse().verifier)
        .unwrap()
        .expect("E1 seed proven");
    assert!(p.report.margin <= 0.0);
    assert!(p.report.region.is_some());
}

/// A proven `V` whose value at 0 lies inside the sampling band leaves rays from 0 no band
/// to sample: the walk ends with that reason (an outcome), not an input error (exit 2 in
/// the CLI); from `V`'s minimizer the same step samples.
#[test]
fn a_band_without_samples_ends_the_walk_with_its_reason() {
    use crate::certificate::format::CertificateFile;
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/certificates/shell-quartic-paper-box-msigma0.04838.json"
    ))
    .unwrap();
    let f = CertificateFile::from_json(&text).unwrap();
    let cand = ShellCandidate::from_certificate(&f.certificates[0]).unwrap();
    let v0 = cand.v(&[0.0; 3]);
    assert!(v0 > 0.9 && v0 < 1.0, "V(0) = {v0}");
    let start = prove(&cand, &coarse().verifier)
        .unwrap()
        .expect("the committed file is proven");
    let mut opts = coarse();
    opts.sampler.beta = 0.1;
    let res = walk_to(&start, 0.05, &opts, (0.01, 0.001), COARSE_SOLVES);
    assert!(res.best.m_sigma() < 0.05);
    assert_eq!(res.solves, 0);
    assert!(
        matches!(res.stop, StopReason::NoSamples { v_origin, .. } if v_origin == v0),
        "{:?}",
        res.stop
    );
    assert!(res.stop.to_string().contains("no sample of the band"));
    let from_minimum = SamplerOptions {
        origin: RayOrigin::Minimizer,
        ..opts.sampler
    };
    assert!(!band_samples(&cand, &from_minimum).shell.is_empty());
}

/// A walk that spends its budget says so, even when the cut-short step also took the step
/// below its floor (here every failed step does: `min_step = step`).
#[test]
fn a_spent_budget_is_reported_as_the_budget() {
    let start = prove(&e1_seed(), &coarse().verifier).unwrap().unwrap();
    let res = walk_to(&start, 0.5, &coarse(), (0.05, 0.05), 1);
    assert!(res.best.m_sigma() < 0.5);
    assert_eq!(res.solves, 1);
    assert_eq!(res.stop, StopReason::Budget { solves: 1 });
    assert_eq!(res.stop.to_string(), "budget of 1 SDP solves spent");
}

#[test]
fn one_homotopy_step_on_the_line_is_proven() {
    let start = prove(&e1_seed(), &coarse().verifier).unwrap().unwrap();
    let res = walk_to(&start, 0.06, &coarse(), (0.01, 0.001), COARSE_SOLVES);
    assert_eq!(res.stop, StopReason::TargetReached, "{:?}", res.trace);
    assert_eq!(res.best.candidate.pbox.m_sigma(), 0.06);
    assert!(matches!(res.best.report.verdict, Verdict::Proven));
    // and the verifier agrees when re-run from scratch
    let again = verify_shell(&res.best.candidate, &coarse().verifier).unwrap();
    assert!(matches!(again.verdict, Verdict::Proven));
}

/// Both ways of solving one step SDP on the same data: `(active-set, all rows, rows)`.
fn both_ways(m_sigma: f64, margin: f64) -> (StepSdp, StepSdp, usize) {
    let seed = e1_seed();
    let mut opts = coarse();
    opts.step.margin = margin;
    let band = band_samples(&seed, &opts.sampler);
    let pbox = seed.pbox.with_m_sigma(m_sigma).unwrap();
    let t_prev = lin_t(&seed).unwrap();
    let solve = |rows: RowSelection| {
        let mut o = opts.clone();
        o.step.rows = rows;
        let problem = StepProblem {
            prev: &seed,
            pbox: &pbox,
            alpha: seed.alpha,
            rho: o.step.rho,
            bound_weight: o.step.bound_weight,
            t_prev,
            pts: &band.shell,
            band: &band,
        };
        solve_step(&problem, &o).unwrap()
    };
    // ψ rows: every sample at both distinct corners of the straight box
    (
        solve(RowSelection::ActiveSet),
        solve(RowSelection::All),
        2 * band.shell.len(),
    )
}

#[test]
fn the_active_set_loop_gives_the_full_row_sdp_answer() {
    let (act, full, rows) = both_ways(0.06, coarse().step.margin);
    assert_eq!(
        (act.result, full.result),
        (SdpResult::Solved, SdpResult::Solved)
    );
    assert_eq!(full.rows_used, rows);
    assert_eq!(full.rounds, 1);
    // far fewer rows, possibly several rounds, the same optimum
    assert!(act.rows_used < rows, "{} of {rows}", act.rows_used);
    let (a, f) = (act.objective, full.objective);
    assert!((a - f).abs() <= 1e-6 * (1.0 + f.abs()), "{a} vs {f}");
    let (pa, pf) = (act.p.unwrap(), full.p.unwrap());
    let scale = pf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = pa
        .iter()
        .zip(&pf)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(diff <= 1e-3 * scale, "P differs by {diff} (scale {scale})");
    // an infeasible twin: a margin of 29% of α on a box three times wider
    let (act, full, _) = both_ways(0.15, 0.29);
    assert_eq!(full.result, SdpResult::PrimalInfeasible);
    assert_eq!(act.result, full.result);
}

/// A proven shrink step can end with a larger ball bound (its objective trades the bound
/// against the margin; with a wide band the quadratic's does on the committed 0.08
/// certificate): it is not kept.
#[test]
fn shrink_never_returns_a_larger_bound_than_its_start() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/certificates/shell-quadratic-straight-v0.6-msigma0.08.json"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut p3 = [[0.0; 3]; 3];
    for (i, row) in p3.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = doc["p"][i][j].as_f64().unwrap();
        }
    }
    let seed = quadratic_seed(
        &p3,
        doc["alpha"].as_f64().unwrap(),
        doc["gamma_b"].as_f64().unwrap(),
        &Gains::PAPER,
        &ParamBox::new(0.6, 0.6, 0.0, 0.08).unwrap(),
    );
    let start = prove(&seed, &coarse().verifier).unwrap().unwrap();
    let b0 = lin_bound(&start.candidate);
    let mut o = coarse();
    o.sampler.beta = 0.5;
    o.step.rho = 0.2;
    o.sampler.rays = 1500;
    let r = shrink(&start, (2, 0.0), &o, &limits(COARSE_SOLVES), &mut |_| {}).unwrap();
    let worse = r
        .trace
        .iter()
        .any(|s| s.verdict == Some(Checked::Proven) && s.bound > b0);
    assert!(
        worse,
        "this box's first proven step is looser than the seed"
    );
    assert!(lin_bound(&r.best.candidate) <= b0);
    assert_eq!(r.best.candidate, start.candidate);
}

#[test]
fn nothing_is_proven_on_the_box_of_simulation_iv() {
    let mut seed = e1_seed();
    seed.pbox = ParamBox::new(0.6, 0.6, 0.0, 1.0).unwrap();
    let opts = coarse();
    assert!(prove(&seed, &opts.verifier).unwrap().is_none());
    let start = prove(&e1_seed(), &opts.verifier).unwrap().unwrap();
    let res = walk_to(&start, 1.0, &opts, (0.95, 0.5), COARSE_SOLVES);
    assert!(
        matches!(res.stop, StopReason::StepFloor { .. }),
        "{:?}",
        res.stop
    );
    assert!(res.best.candidate.pbox.m_sigma() < 1.0);
}

/// The committed quartic certificate of Simulation V's box (straight 0.3 m/s, M_σ = 0.5).
fn committed_quartic() -> ShellCandidate {
    use crate::certificate::format::CertificateFile;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/certificates/shell-quartic-straight-v0.3-msigma0.5.json"
    );
    let doc = CertificateFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    ShellCandidate::from_certificate(&doc.certificates[0]).unwrap()
}

/// The frontier's last class: the quartic's V lifted into the sextic and continued with the
/// sextic's options goes beyond the quartic's M_σ, and what it proved exports into a
/// certificate that `verify` accepts (its proofs are held to verify's cell cap). Fewer rays
/// than the frontier's keep the test short.
#[test]
fn the_sextic_class_continues_a_quartic_and_its_result_exports() {
    use crate::certificate::format::MAX_VERIFY_CELLS;
    let q = committed_quartic();
    let m0 = q.pbox.m_sigma();
    let hi = m0 * 1.043;
    let frontier = NonlinearPlan::frontier(hi);
    let mut sextic = frontier.walk[2].clone();
    assert_eq!(sextic.basis, Basis::Sextic);
    assert!(sextic.options.verifier.max_cells <= MAX_VERIFY_CELLS);
    assert_eq!(sextic.options.step.guards, Guards::BandAndOutward);
    assert_eq!(sextic.options.sampler.cex_shells, 2);
    sextic.options.sampler.rays = 600;
    let plan = NonlinearPlan {
        walk: vec![sextic],
        budget: 8,
        ..NonlinearPlan::resume(q.clone(), hi, SearchOptions::default())
    };
    let out = certify_nonlinear(&Gains::PAPER, &q.pbox, &plan, |_| {}).unwrap();
    let r = &out.walk.stages[0];
    assert_eq!((r.basis, r.from_m_sigma), (Basis::Sextic, m0));
    assert!(r.reached_m_sigma > m0, "{r:?}");
    let best = out.walk.best.as_ref().unwrap();
    assert_eq!(best.candidate.basis, Basis::Sextic);
    assert!(best.report.cells <= MAX_VERIFY_CELLS);
    let Some(Ok(c)) = &out.walk_certificate else {
        panic!(
            "the class's result does not export: {:?}",
            out.walk_certificate
        )
    };
    assert!(crate::certificate::verify::verify(c).unwrap().is_valid());
}

/// The last class's share: never the whole of a small budget (`--budget 1` still walks).
#[test]
fn the_reserve_of_the_last_class_is_at_most_a_quarter_of_the_budget() {
    let r = NonlinearPlan::frontier(0.1).reserve_last.unwrap();
    let share = |budget: usize| r.most.min(budget / r.divisor);
    assert_eq!((share(400), share(100), share(3)), (40, 25, 0));
    assert!(
        NonlinearPlan::frontier_with(0.1, Some(Basis::Quartic), None)
            .unwrap()
            .reserve_last
            .is_none()
    );
}

/// A time limit stops the walk where it is and still answers with what was proven (here the
/// seed, exported); the observer saw the seed and no step.
#[test]
fn a_time_limit_ends_the_walk_with_what_was_proven() {
    let seed = e1_seed();
    let mut plan = NonlinearPlan::resume(seed.clone(), 0.2, coarse());
    plan.time_limit = Some(std::time::Duration::from_nanos(1));
    let mut seen = Vec::new();
    let out = certify_nonlinear(&Gains::PAPER, &seed.pbox, &plan, |e: &Event<'_>| {
        seen.push(match e {
            Event::Seeded { .. } => "seed",
            Event::Step { .. } => "step",
            Event::StageDone { .. } => "stage",
            Event::Exported { .. } => "export",
        })
    })
    .unwrap();
    assert_eq!(out.walk.status, WalkStatus::Stalled);
    assert!(
        matches!(out.walk.stop, StopReason::TimeLimit { .. }),
        "{:?}",
        out.walk.stop
    );
    assert_eq!(out.proven_m_sigma(), Some(0.05));
    assert!(matches!(out.walk_certificate, Some(Ok(_))));
    assert_eq!(seen, ["seed", "stage", "export"]);
}

/// `certify`'s plan without shrink on the line at M_σ = 0.05, where the quadratic walk reaches
/// the box: the richer bases are the walk's own V (not exported twice), the trig basis has no
/// seed, the quadratic is certified, and the observer saw every step the walk took.
#[test]
fn the_certify_plan_reports_every_branch_by_its_status() {
    let pbox = ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap();
    let mut plan = NonlinearPlan::certify_with_shrink(0);
    plan.walk[0].options.sampler.rays = 400;
    let steps = std::sync::atomic::AtomicUsize::new(0);
    let out = certify_nonlinear(&Gains::PAPER, &pbox, &plan, |e: &Event<'_>| {
        if let Event::Step {
            line: Line::Walk, ..
        } = e
        {
            steps.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    })
    .unwrap();
    assert_eq!(out.walk.status, WalkStatus::Reached);
    let attempts: usize = out.walk.stages.iter().map(|s| s.attempts).sum();
    assert_eq!(steps.into_inner(), attempts);
    let status: Vec<_> = out.branches.iter().map(|b| (b.basis, &b.status)).collect();
    assert!(matches!(
        status[0],
        (Basis::Quartic, BranchStatus::SameAsWalk)
    ));
    assert!(matches!(status[1], (Basis::Trig, BranchStatus::NoSeed)));
    assert!(matches!(
        status[2],
        (Basis::Lifted, BranchStatus::SameAsWalk)
    ));
    assert!(matches!(
        status[3],
        (Basis::Quadratic, BranchStatus::Certified(_))
    ));
    let c = out.certificate().unwrap();
    assert_eq!(c.shell_claims().unwrap().basis, Basis::Quadratic);
    assert!(crate::certificate::verify::verify(c).unwrap().is_valid());
}
