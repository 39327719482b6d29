//! Behaviour tests of the integrator: closed-form problems, classical test orbits,
//! convergence order, dense output, counters and every error path.

// Reference values keep the digits they were published with.
#![allow(clippy::excessive_precision)]

use std::ops::ControlFlow;

use super::*;

/// Deterministic xorshift64* generator, so the "random" cases are reproducible.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// `ẏ = cos(t)·y`: non-autonomous, `y(t) = y(t0)·exp(sin t − sin t0)`.
struct CosGrowth {
    calls: u64,
}

impl System<1> for CosGrowth {
    fn rhs(&mut self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        self.calls += 1;
        dy[0] = t.cos() * y[0];
    }
}

/// `ẏ = −2t·y` in two components with different initial values: `y = y0·exp(t0² − t²)`.
struct Gaussian;

impl System<2> for Gaussian {
    fn rhs(&mut self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = -2.0 * t * y[0];
        dy[1] = -2.0 * t * y[1];
    }
}

/// Harmonic oscillator `ẍ = −ω²x`.
struct Oscillator {
    omega: f64,
}

impl System<2> for Oscillator {
    fn rhs(&mut self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -self.omega * self.omega * y[0];
    }
}

/// The restricted three-body problem of Hairer–Nørsett–Wanner (the Arenstorf orbit).
struct Arenstorf;

const ARENSTORF_MU: f64 = 0.012277471;
const ARENSTORF_T: f64 = 17.0652165601579625588917206249;
const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];

impl System<4> for Arenstorf {
    fn rhs(&mut self, _t: f64, y: &[f64; 4], dy: &mut [f64; 4]) {
        let mu = ARENSTORF_MU;
        let mup = 1.0 - mu;
        let r1 = ((y[0] + mu).powi(2) + y[1] * y[1]).powf(1.5);
        let r2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = y[0] + 2.0 * y[3] - mup * (y[0] + mu) / r1 - mu * (y[0] - mup) / r2;
        dy[3] = y[1] - 2.0 * y[2] - mup * y[1] / r1 - mu * y[1] / r2;
    }
}

fn tight() -> Options {
    Options::default()
}

fn solver<const N: usize>(opts: Options) -> Dop853<N> {
    Dop853::new(opts).expect("valid options")
}

/// Runs with a step observer and returns the step boundaries `(t_start, t_end)`.
fn step_boundaries<S: System<N>, const N: usize>(
    opts: Options,
    sys: &mut S,
    t0: f64,
    t1: f64,
    y0: [f64; N],
) -> (Vec<(f64, f64)>, Stats) {
    let mut steps = Vec::new();
    let mut y = y0;
    let stats = solver::<N>(opts)
        .integrate_with_steps(
            sys,
            t0,
            t1,
            &mut y,
            &[],
            |_, _| {},
            |d| {
                steps.push((d.t_start(), d.t_end()));
                ControlFlow::Continue(())
            },
        )
        .expect("integrates");
    (steps, stats)
}

#[test]
fn non_autonomous_closed_form_over_a_long_interval() {
    // The relative error of this linear problem is the sum of the local errors (it is
    // neither amplified nor damped), so it grows with the number of steps: about 1e-11
    // after 10 time units, about 1e-9 after 200 at rtol = 1e-12 (dop853.f behaves alike).
    let mut rng = Rng(0x5eed_0001);
    for (length, bound) in [(10.0, 3e-11), (200.0, 2e-9)] {
        for _ in 0..5 {
            let t0 = rng.range(-3.0, 3.0);
            let y0 = rng.range(0.5, 2.0);
            let t1 = t0 + length;
            let mut y = [y0];
            let mut sys = CosGrowth { calls: 0 };
            let stats = solver(tight())
                .integrate(&mut sys, t0, t1, &mut y, &[], |_, _| {})
                .unwrap();
            let exact = y0 * (t1.sin() - t0.sin()).exp();
            let rel = (y[0] - exact).abs() / exact;
            assert!(rel <= bound, "[{t0}, {t1}]: rel err {rel:e} ({stats:?})");
            assert!(rel <= 1e-12 * stats.accepted as f64, "{rel:e} vs {stats:?}");
            assert_eq!(stats.rhs_evaluations, sys.calls);
        }
    }
    // Second problem: decaying Gaussian, where the absolute tolerance governs the tail.
    let mut y = [1.0, -3.0];
    solver(tight())
        .integrate(&mut Gaussian, 0.0, 3.0, &mut y, &[], |_, _| {})
        .unwrap();
    let g = (-9.0f64).exp();
    assert!(
        (y[0] - g).abs() < 1e-12 && (y[1] + 3.0 * g).abs() < 3e-12,
        "{y:?}"
    );
}

#[test]
fn harmonic_oscillator_energy_over_1000_periods() {
    let omega = 2.0;
    let period = 2.0 * std::f64::consts::PI / omega;
    let opts = Options {
        rtol: 1e-13,
        atol: 1e-13,
        ..Options::default()
    };
    let mut y = [1.0, 0.0];
    let energy = |y: &[f64; 2]| 0.5 * y[1] * y[1] + 0.5 * omega * omega * y[0] * y[0];
    let e0 = energy(&y);
    let stats = solver(opts)
        .integrate(
            &mut Oscillator { omega },
            0.0,
            1000.0 * period,
            &mut y,
            &[],
            |_, _| {},
        )
        .unwrap();
    let drift = (energy(&y) - e0).abs() / e0;
    assert!(drift < 1e-9, "relative energy drift {drift:e}");
    // Back at the start after whole periods.
    assert!((y[0] - 1.0).abs() < 1e-8 && y[1].abs() < 2e-8, "{y:?}");
    assert!(stats.accepted > 1000, "{stats:?}");
}

#[test]
fn arenstorf_orbit_closes_after_one_period() {
    let mut y = ARENSTORF_Y0;
    let stats = solver(tight())
        .integrate(&mut Arenstorf, 0.0, ARENSTORF_T, &mut y, &[], |_, _| {})
        .unwrap();
    let dist = y
        .iter()
        .zip(ARENSTORF_Y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(dist < 1e-7, "returns within {dist:e}: {y:?}");
    // Hairer's driver needs a few hundred steps at 1e-10; at 1e-12 the count grows like
    // tol^(−1/8), i.e. by about 1.8×.
    assert!(
        (200..=1500).contains(&stats.accepted),
        "unexpected step count {stats:?}"
    );
    // At a loose tolerance the orbit is visibly less closed and the steps fewer.
    let mut loose = ARENSTORF_Y0;
    let loose_stats = solver(Options {
        rtol: 1e-7,
        atol: 1e-7,
        ..Options::default()
    })
    .integrate(&mut Arenstorf, 0.0, ARENSTORF_T, &mut loose, &[], |_, _| {})
    .unwrap();
    assert!(loose_stats.accepted * 2 < stats.accepted, "{loose_stats:?}");
    let loose_dist = (loose[0] - ARENSTORF_Y0[0]).abs();
    assert!(loose_dist > 10.0 * dist, "{loose_dist:e} vs {dist:e}");
}

/// Largest error at the step ends of a fixed-step run (`h_init = h_max = h` and tolerances
/// so loose that every step is accepted at size `h`).
fn fixed_step_error<S: System<1>>(sys: &mut S, h: f64, t1: f64, exact: fn(f64) -> f64) -> f64 {
    let opts = Options {
        rtol: 1e3,
        atol: 1e3,
        h_init: Some(h),
        h_max: h,
        ..Options::default()
    };
    let mut y = [exact(0.0)];
    let mut worst = 0.0f64;
    let stats = solver(opts)
        .integrate_with_steps(
            sys,
            0.0,
            t1,
            &mut y,
            &[],
            |_, _| {},
            |d| {
                assert!((d.t_end() - d.t_start() - h).abs() < 1e-12, "fixed steps");
                worst = worst.max((d.eval(d.t_end())[0] - exact(d.t_end())).abs());
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    assert_eq!(
        (stats.rejected, stats.accepted),
        (0, (t1 / h).round() as u64)
    );
    worst
}

#[test]
fn fixed_step_convergence_order_is_eight() {
    // Maximum over the trajectory rather than the end value, which for oscillating
    // problems can profit from cancellation.
    let cases: [(&str, Vec<f64>); 2] = [
        (
            "cos",
            [1.0, 0.5, 0.25, 0.125]
                .map(|h| fixed_step_error(&mut CosGrowth { calls: 0 }, h, 4.0, |t| t.sin().exp()))
                .to_vec(),
        ),
        (
            "gaussian",
            [0.5, 0.25, 0.125, 0.0625]
                .map(|h| fixed_step_error(&mut Gaussian1, h, 2.0, |t| (-t * t).exp()))
                .to_vec(),
        ),
    ];
    for (name, errors) in cases {
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            // 2⁸ = 256 in theory; 2⁷ ≤ ratio ≤ 2⁹ leaves room for pre-asymptotic terms.
            assert!(
                (128.0..=512.0).contains(&ratio),
                "{name}: error ratio {ratio} on halving h (errors {errors:?})"
            );
        }
    }
}

/// `ẏ = −2t·y` in one component.
struct Gaussian1;

impl System<1> for Gaussian1 {
    fn rhs(&mut self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = -2.0 * t * y[0];
    }
}

/// Worst dense-output error on `grid` and worst error at the step ends, for `ẏ = cos(t)·y`.
fn dense_and_step_end_errors(opts: Options, t1: f64, grid: &[f64]) -> (f64, f64) {
    let exact = |t: f64| t.sin().exp();
    let mut dense = 0.0f64;
    let mut ends = 0.0f64;
    let mut y = [1.0];
    solver(opts)
        .integrate_with_steps(
            &mut CosGrowth { calls: 0 },
            0.0,
            t1,
            &mut y,
            grid,
            |t, y| dense = dense.max((y[0] - exact(t)).abs()),
            |d| {
                ends = ends.max((d.eval(d.t_end())[0] - exact(d.t_end())).abs());
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    (dense, ends)
}

#[test]
fn dense_output_matches_closed_form_on_a_random_grid() {
    let mut rng = Rng(0x5eed_0002);
    let (t0, t1) = (0.0, 2.0 * std::f64::consts::PI);
    let mut grid: Vec<f64> = (0..2000).map(|_| rng.range(t0, t1)).collect();
    grid.push(t0);
    grid.push(t1);
    grid.sort_by(f64::total_cmp);
    let mut seen = Vec::with_capacity(grid.len());
    let mut y = [1.0];
    solver(tight())
        .integrate(
            &mut CosGrowth { calls: 0 },
            t0,
            t1,
            &mut y,
            &grid,
            |t, y| seen.push((t, y[0])),
        )
        .unwrap();
    assert_eq!(seen.len(), grid.len());
    let mut worst = 0.0f64;
    for (&(t, v), &g) in seen.iter().zip(&grid) {
        assert_eq!(t, g, "observer called at the grid times in order");
        worst = worst.max((v - t.sin().exp()).abs());
    }
    // The interpolant is not error-controlled: its worst error (about 1e-10 here, in the
    // long steps near t = 3π/2) exceeds the step-end error by a factor of ten or so.
    assert!(worst < 2e-10, "worst dense-output error {worst:e}");
    // Exactly y0 at t0 and exactly the returned state at t1.
    assert_eq!(seen[0], (t0, 1.0));
    assert_eq!(*seen.last().unwrap(), (t1, y[0]));

    // At tight tolerances the interpolant stays within a modest factor of the error at the
    // step ends (a cubic Hermite interpolant would be near 1e-6 with these steps).
    for tol in [1e-12, 1e-13] {
        let opts = Options {
            rtol: tol,
            atol: tol,
            ..Options::default()
        };
        let (dense, ends) = dense_and_step_end_errors(opts, t1, &grid);
        assert!(
            dense <= 30.0 * ends,
            "tol {tol:e}: dense {dense:e} vs step ends {ends:e}"
        );
    }
}

#[test]
fn dense_output_local_error_is_of_order_7() {
    // One step of size h from the exact state: the interpolation error inside the step is
    // O(h⁸) (ratio 2⁸ on halving h), at the step end O(h⁹).
    let t0: f64 = 0.7;
    let local = |h: f64| {
        let opts = Options {
            rtol: 1e3,
            atol: 1e3,
            h_init: Some(h),
            ..Options::default()
        };
        let mut y = [t0.sin().exp()];
        let mut err = [0.0; 3];
        solver(opts)
            .integrate_with_steps(
                &mut CosGrowth { calls: 0 },
                t0,
                t0 + h,
                &mut y,
                &[],
                |_, _| {},
                |d| {
                    for (e, s) in err.iter_mut().zip([0.5, 0.75, 1.0]) {
                        let t = t0 + s * h;
                        *e = (d.eval(t)[0] - t.sin().exp()).abs();
                    }
                    ControlFlow::Continue(())
                },
            )
            .unwrap();
        err
    };
    let (coarse, fine) = (local(0.2), local(0.1));
    for j in 0..2 {
        let ratio = coarse[j] / fine[j];
        assert!((128.0..=600.0).contains(&ratio), "inside: ratio {ratio}");
    }
    assert!(
        coarse[2] < 1e-2 * coarse[0],
        "the step end is far more accurate: {coarse:?}"
    );
}

#[test]
fn splitting_the_interval_changes_the_result_only_at_tolerance_level() {
    let mut rng = Rng(0x5eed_0003);
    for _ in 0..5 {
        let a = rng.range(1.0, 9.0);
        let mut whole = ARENSTORF_Y0;
        let mut split = ARENSTORF_Y0;
        let mut s = solver(tight());
        let total = s
            .integrate(&mut Arenstorf, 0.0, 10.0, &mut whole, &[], |_, _| {})
            .unwrap();
        let mut parts = s
            .integrate(&mut Arenstorf, 0.0, a, &mut split, &[], |_, _| {})
            .unwrap();
        parts += s
            .integrate(&mut Arenstorf, a, 10.0, &mut split, &[], |_, _| {})
            .unwrap();
        let diff = whole
            .iter()
            .zip(&split)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(diff < 1e-8, "split at {a}: differs by {diff:e}");
        assert!(
            diff > 0.0,
            "split at {a} is bit-identical: steps not restarted?"
        );
        // The split run restarts: more evaluations but not wildly more.
        assert!(parts.rhs_evaluations > total.rhs_evaluations);
        assert!(
            parts.accepted < total.accepted + 40,
            "{parts:?} vs {total:?}"
        );
    }
}

#[test]
fn counters_follow_the_documented_formula() {
    let (t0, t1) = (0.0, 12.0);
    for h_init in [None, Some(0.01)] {
        let opts = Options {
            h_init,
            ..Options::default()
        };
        let heuristic = u64::from(h_init.is_none());
        let mut sys = Arenstorf;
        let (bounds, with_steps) = step_boundaries(opts, &mut sys, t0, t1, ARENSTORF_Y0);
        assert_eq!(with_steps.steps, with_steps.accepted + with_steps.rejected);
        assert!(with_steps.rejected > 0, "the orbit forces rejections");
        assert_eq!(bounds.len() as u64, with_steps.accepted);
        assert_eq!(
            with_steps.rhs_evaluations,
            1 + heuristic + 11 * with_steps.steps + 4 * with_steps.accepted
        );
        // Steps tile [t0, t1] and the last one ends exactly at t1.
        assert_eq!(bounds[0].0, t0);
        assert_eq!(bounds.last().unwrap().1, t1);
        for w in bounds.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }

        // With a grid, dense output is formed only for steps with a grid time inside.
        let mut rng = Rng(0x5eed_0004);
        let mut grid: Vec<f64> = (0..25).map(|_| rng.range(t0, t1)).collect();
        grid.push(bounds[3].1); // a grid time on a step end needs no dense output
        grid.sort_by(f64::total_cmp);
        let dense_steps = bounds
            .iter()
            .filter(|(a, b)| grid.iter().any(|g| a < g && g < b))
            .count() as u64;
        assert!(dense_steps > 0 && dense_steps < with_steps.accepted);
        let mut counted = Counting {
            inner: Arenstorf,
            calls: 0,
        };
        let mut y = ARENSTORF_Y0;
        let stats = solver(opts)
            .integrate(&mut counted, t0, t1, &mut y, &grid, |_, _| {})
            .unwrap();
        assert_eq!(
            stats.steps, with_steps.steps,
            "grid must not change the steps"
        );
        assert_eq!(stats.rhs_evaluations, counted.calls);
        assert_eq!(
            stats.rhs_evaluations,
            1 + heuristic + 11 * stats.steps + stats.accepted + 3 * dense_steps
        );
    }
}

struct Counting<S> {
    inner: S,
    calls: u64,
}

impl<S: System<N>, const N: usize> System<N> for Counting<S> {
    fn rhs(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.calls += 1;
        self.inner.rhs(t, y, dy);
    }
}

#[test]
fn h_max_is_honoured_and_steps_grow_without_it() {
    let opts = Options {
        h_max: 0.05,
        ..Options::default()
    };
    let (bounds, _) = step_boundaries(opts, &mut Gaussian, 0.0, 3.0, [1.0, 1.0]);
    assert!(bounds.iter().all(|(a, b)| b - a <= 0.05 * (1.0 + 1e-12)));
    let (free, _) = step_boundaries(tight(), &mut Gaussian, 0.0, 3.0, [1.0, 1.0]);
    assert!(free.iter().any(|(a, b)| b - a > 0.05));
}

#[test]
fn step_observer_sees_dense_steps_and_can_stop_early() {
    let mut y = [1.0];
    let mut peak = (0.0, 0.0);
    let mut stopped_at = f64::NAN;
    let stats = solver(tight())
        .integrate_with_steps(
            &mut CosGrowth { calls: 0 },
            0.0,
            10.0,
            &mut y,
            &[],
            |_, _| {},
            |d| {
                // Dense samples inside each step.
                for j in 0..=10 {
                    let t = d.t_start() + (d.t_end() - d.t_start()) * j as f64 / 10.0;
                    let v = d.eval(t)[0];
                    assert!((v - t.sin().exp()).abs() < 1e-10);
                    if v > peak.1 {
                        peak = (t, v);
                    }
                }
                assert_eq!(d.y_start()[0], d.eval(d.t_start())[0]);
                stopped_at = d.t_end();
                if d.t_end() > 5.0 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )
        .unwrap();
    // Maximum of exp(sin t) at π/2.
    assert!(
        (peak.0 - std::f64::consts::FRAC_PI_2).abs() < 0.05,
        "{peak:?}"
    );
    assert!(stopped_at > 5.0 && stopped_at < 10.0);
    assert!(
        (y[0] - stopped_at.sin().exp()).abs() < 1e-11,
        "y is y(t_end)"
    );
    assert!(stats.accepted > 0);
}

#[test]
fn workspace_is_reusable_and_calls_are_independent() {
    let mut s = solver::<1>(tight());
    let mut first = [1.0];
    let a = s
        .integrate(
            &mut CosGrowth { calls: 0 },
            0.0,
            7.0,
            &mut first,
            &[],
            |_, _| {},
        )
        .unwrap();
    // Something else in between.
    let mut other = [2.0];
    s.integrate(
        &mut CosGrowth { calls: 0 },
        -4.0,
        1.0,
        &mut other,
        &[],
        |_, _| {},
    )
    .unwrap();
    let mut again = [1.0];
    let b = s
        .integrate(
            &mut CosGrowth { calls: 0 },
            0.0,
            7.0,
            &mut again,
            &[],
            |_, _| {},
        )
        .unwrap();
    assert_eq!(first, again);
    assert_eq!(a, b);
    let mut sum = a;
    sum += b;
    assert_eq!(sum.rhs_evaluations, 2 * a.rhs_evaluations);
    assert_eq!(sum.steps, 2 * a.steps);
    assert_eq!(s.options(), &tight());
}

#[test]
fn invalid_options_are_rejected_with_the_rule() {
    let cases: [(Options, &str); 6] = [
        (
            Options {
                rtol: 0.0,
                ..tight()
            },
            "invalid ODE options: rtol must be finite and > 10·f64::EPSILON (got 0.0)",
        ),
        (
            Options {
                rtol: f64::NAN,
                ..tight()
            },
            "invalid ODE options: rtol must be finite and > 10·f64::EPSILON (got NaN)",
        ),
        (
            Options {
                atol: -1e-9,
                ..tight()
            },
            "invalid ODE options: atol must be finite and > 0 (got -1e-9)",
        ),
        (
            Options {
                h_init: Some(0.0),
                ..tight()
            },
            "invalid ODE options: h_init must be finite and > 0 (got 0.0)",
        ),
        (
            Options {
                h_max: f64::NAN,
                ..tight()
            },
            "invalid ODE options: h_max must be > 0 (+inf allowed) (got NaN)",
        ),
        (
            Options {
                max_steps: 0,
                ..tight()
            },
            "invalid ODE options: max_steps must be >= 1 (got 0.0)",
        ),
    ];
    for (opts, message) in cases {
        let err = Dop853::<1>::new(opts).unwrap_err();
        assert!(matches!(err, OdeError::InvalidOptions { .. }));
        assert_eq!(err.to_string(), message);
    }
    assert!(Dop853::<1>::new(Options {
        rtol: 1e-14,
        h_init: Some(1e-3),
        ..tight()
    })
    .is_ok());
}

#[test]
fn invalid_intervals_and_grids_are_rejected_before_any_evaluation() {
    let mut s = solver::<1>(tight());
    let mut sys = CosGrowth { calls: 0 };
    let mut y = [1.0];
    for (t0, t1) in [
        (1.0, 1.0),
        (2.0, 1.0),
        (0.0, f64::INFINITY),
        (f64::NAN, 1.0),
    ] {
        let err = s
            .integrate(&mut sys, t0, t1, &mut y, &[], |_, _| {})
            .unwrap_err();
        assert!(matches!(err, OdeError::InvalidInterval { .. }), "{err}");
    }
    let bad_grids: [(&[f64], usize); 4] = [
        (&[0.5, 0.2], 1),
        (&[-0.1], 0),
        (&[0.0, 1.5], 1),
        (&[0.3, f64::NAN], 1),
    ];
    for (grid, index) in bad_grids {
        let err = s
            .integrate(&mut sys, 0.0, 1.0, &mut y, grid, |_, _| {})
            .unwrap_err();
        match err {
            OdeError::InvalidGrid { index: i, t } => {
                assert_eq!(i, index);
                assert!(
                    t.to_bits() == grid[index].to_bits(),
                    "{t} vs {}",
                    grid[index]
                );
            }
            other => panic!("expected InvalidGrid, got {other}"),
        }
    }
    assert_eq!(sys.calls, 0);
    assert_eq!(y, [1.0]);
    assert_eq!(
        OdeError::InvalidGrid { index: 1, t: 0.2 }.to_string(),
        "invalid output grid at index 1 (t = 0.2): times must be ascending and inside [t0, t1]"
    );
    // Duplicates are fine and reported each time.
    let mut n = 0;
    s.integrate(
        &mut sys,
        0.0,
        1.0,
        &mut y,
        &[0.0, 0.5, 0.5, 1.0, 1.0],
        |_, _| n += 1,
    )
    .unwrap();
    assert_eq!(n, 5);
}

/// Right-hand side that turns NaN for `t > t_bad`.
struct NanAfter {
    t_bad: f64,
}

impl System<1> for NanAfter {
    fn rhs(&mut self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = if t > self.t_bad { f64::NAN } else { -y[0] };
    }
}

#[test]
fn nan_in_the_rhs_is_reported_not_integrated_through() {
    let mut s = solver::<1>(tight());
    // From the start.
    let mut y = [1.0];
    let err = s
        .integrate(
            &mut NanAfter { t_bad: -1.0 },
            0.0,
            2.0,
            &mut y,
            &[],
            |_, _| {},
        )
        .unwrap_err();
    assert_eq!(err, OdeError::NonFinite { t: 0.0 });
    // Midway: steps into the bad region are rejected until h underflows at t_bad.
    let mut y = [1.0];
    let err = s
        .integrate(
            &mut NanAfter { t_bad: 1.0 },
            0.0,
            2.0,
            &mut y,
            &[],
            |_, _| {},
        )
        .unwrap_err();
    match err {
        OdeError::NonFinite { t } => assert!((t - 1.0).abs() < 1e-12, "t = {t}"),
        other => panic!("expected NonFinite, got {other}"),
    }
    assert!(
        (y[0] - (-1.0f64).exp()).abs() < 1e-10,
        "y is the last good state"
    );
    // Non-finite initial state.
    let mut y = [f64::INFINITY];
    let err = s
        .integrate(
            &mut CosGrowth { calls: 0 },
            0.0,
            1.0,
            &mut y,
            &[],
            |_, _| {},
        )
        .unwrap_err();
    assert_eq!(err, OdeError::NonFinite { t: 0.0 });
}

/// `ẏ = y²`, `y(0) = 1`: blows up at `t = 1`.
struct Blowup;

impl System<1> for Blowup {
    fn rhs(&mut self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = y[0] * y[0];
    }
}

#[test]
fn finite_time_blowup_fails_instead_of_hanging() {
    let mut y = [1.0];
    let err = solver::<1>(tight())
        .integrate(&mut Blowup, 0.0, 2.0, &mut y, &[], |_, _| {})
        .unwrap_err();
    match err {
        OdeError::StepSizeUnderflow { t, .. } | OdeError::NonFinite { t } => {
            assert!((t - 1.0).abs() < 1e-6, "stopped at t = {t}")
        }
        other => panic!("unexpected {other}"),
    }
    assert!(y[0] > 1e6, "got close to the singularity: y = {}", y[0]);
}

#[test]
fn max_steps_is_enforced() {
    let opts = Options {
        max_steps: 50,
        ..tight()
    };
    let mut y = ARENSTORF_Y0;
    let err = solver(opts)
        .integrate(&mut Arenstorf, 0.0, ARENSTORF_T, &mut y, &[], |_, _| {})
        .unwrap_err();
    match err {
        OdeError::TooManySteps { t, steps } => {
            assert_eq!(steps, 50);
            assert!(t > 0.0 && t < ARENSTORF_T);
        }
        other => panic!("unexpected {other}"),
    }
    // One more than needed suffices.
    let (_, stats) = step_boundaries(tight(), &mut Gaussian, 0.0, 1.0, [1.0, 1.0]);
    let mut y = [1.0, 1.0];
    let exact = Options {
        max_steps: stats.steps,
        ..tight()
    };
    assert!(solver(exact)
        .integrate(&mut Gaussian, 0.0, 1.0, &mut y, &[], |_, _| {})
        .is_ok());
}

/// Van der Pol, `ε = 1e-3`: the numbers `dop853.f` itself prints for this run (as quoted
/// by the `russell_ode` test suite, which compares against the Fortran code).
struct VanDerPol;

impl System<2> for VanDerPol {
    fn rhs(&mut self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / 1e-3;
    }
}

#[test]
fn van_der_pol_reproduces_the_step_counts_of_dop853_f() {
    let opts = Options {
        rtol: 1e-9,
        atol: 1e-9,
        h_init: Some(1e-6),
        ..Options::default()
    };
    let mut y = [2.0, 0.0];
    let stats = solver(opts)
        .integrate(&mut VanDerPol, 0.0, 2.0, &mut y, &[], |_, _| {})
        .unwrap();
    // Same controller, same decisions: identical counts.
    assert_eq!(
        (stats.steps, stats.accepted, stats.rejected),
        (1469, 1348, 121)
    );
    // dop853.f reports NFCN = 21553 with dense output at every step; it counts 2 initial
    // evaluations where we count the 1 made when h_init is given.
    assert_eq!(stats.rhs_evaluations + 3 * stats.accepted, 21553 - 1);
    assert!((y[0] - 1.763234540172087).abs() < 1e-12, "{y:?}");
    assert!((y[1] + 0.8356886819301910).abs() < 1e-11, "{y:?}");
}

#[test]
fn integrator_can_be_sent_to_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Dop853<6>>();
    assert_send_sync::<DenseStep<6>>();
    assert_send_sync::<OdeError>();
}

#[test]
fn a_grid_observer_that_breaks_ends_the_call_at_the_end_of_that_step() {
    let grid: Vec<f64> = (0..=100).map(|k| 0.1 * k as f64).collect();
    let opts = Options {
        rtol: 1e-10,
        atol: 1e-10,
        ..Options::default()
    };
    let mut full = Dop853::<1>::new(opts).unwrap();
    let mut y_full = [1.0];
    let mut all = Vec::new();
    full.integrate(
        &mut CosGrowth { calls: 0 },
        0.0,
        10.0,
        &mut y_full,
        &grid,
        |t, y| all.push((t, y[0])),
    )
    .unwrap();
    assert_eq!(all.len(), 101);

    let mut ode = Dop853::<1>::new(opts).unwrap();
    let mut y = [1.0];
    let mut seen = Vec::new();
    let st = ode
        .integrate_until(
            &mut CosGrowth { calls: 0 },
            0.0,
            10.0,
            &mut y,
            &grid,
            |t, y| {
                seen.push((t, y[0]));
                if t >= 3.0 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )
        .unwrap();
    // The samples up to the break are those of the uninterrupted call, then nothing more.
    assert_eq!(seen.len(), 31);
    assert_eq!(seen[..], all[..31]);
    assert!(st.accepted > 0);
    // y is the state at the end of the step that held t = 3, on the exact solution.
    let exact = |t: f64| t.sin().exp();
    assert!(y[0] != 1.0 && (y[0] - exact(3.0)).abs() < 0.5);

    // A break at t0 ends the call before the first step, y unchanged.
    let mut y = [1.0];
    let st = ode
        .integrate_until(
            &mut CosGrowth { calls: 0 },
            0.0,
            10.0,
            &mut y,
            &grid,
            |_, _| ControlFlow::Break(()),
        )
        .unwrap();
    assert_eq!((y, st), ([1.0], Stats::default()));
}
