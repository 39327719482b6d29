//! Benchmark of the in-house DOP853 on the closed-loop robot model (6 states, 800 s,
//! rtol = atol = 1e-12). Run with `cargo run --release --example bench_ode`.
//!
//! The model is a self-contained copy of the tracking loop (the real one lives in
//! `slipcert::model`): reference (x_ref, y_ref, th_ref) driven by v_ref = 0.6, w_ref = 0;
//! robot (x, y, th) with lateral slip sigma = 0.1 under the Fierro–Lewis law with
//! k1 = 1, k2 = 22, k3 = 0.8. Target: ≤ 3 ms per integration (SciPy's DOP853: ~120 ms,
//! ~15,000 right-hand-side evaluations).

use std::hint::black_box;
use std::time::{Duration, Instant};

use slipcert::ode::{Dop853, Options, Stats, System};

struct Robot {
    v_ref: f64,
    w_ref: f64,
    sigma: f64,
}

impl System<6> for Robot {
    fn rhs(&mut self, _t: f64, s: &[f64; 6], ds: &mut [f64; 6]) {
        let [x_ref, y_ref, th_ref, x, y, th] = *s;
        let (sin_th, cos_th) = th.sin_cos();
        let (sin_ref, cos_ref) = th_ref.sin_cos();
        let (dx, dy) = (x_ref - x, y_ref - y);
        let e1 = cos_th * dx + sin_th * dy;
        let e2 = -sin_th * dx + cos_th * dy;
        let e3 = th_ref - th;
        let v = self.v_ref + 1.0 * e1;
        let w = self.w_ref + 22.0 * e2 * self.v_ref + 0.8 * e3;
        ds[0] = self.v_ref * cos_ref;
        ds[1] = self.v_ref * sin_ref;
        ds[2] = self.w_ref;
        ds[3] = v * (cos_th - self.sigma * sin_th);
        ds[4] = v * (sin_th + self.sigma * cos_th);
        ds[5] = w;
    }
}

fn run(solver: &mut Dop853<6>) -> ([f64; 6], Stats) {
    let mut robot = Robot {
        v_ref: 0.6,
        w_ref: 0.0,
        sigma: 0.1,
    };
    let mut state = [0.0, 0.0, 0.0, 0.5, -0.75, -std::f64::consts::FRAC_PI_6];
    let stats = solver
        .integrate(&mut robot, 0.0, 800.0, &mut state, &[], |_, _| {})
        .expect("the robot model integrates");
    (state, stats)
}

fn main() {
    let mut solver = Dop853::<6>::new(Options::default()).expect("default options are valid");
    let (state, stats) = run(&mut solver);
    const REPETITIONS: usize = 200;
    let mut times: Vec<Duration> = (0..REPETITIONS)
        .map(|_| {
            let start = Instant::now();
            black_box(run(black_box(&mut solver)));
            start.elapsed()
        })
        .collect();
    times.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("DOP853, robot model, 800 s, rtol = atol = 1e-12, {REPETITIONS} repetitions");
    println!(
        "time: min {:.3} ms, median {:.3} ms, max {:.3} ms",
        ms(times[0]),
        ms(times[REPETITIONS / 2]),
        ms(times[REPETITIONS - 1])
    );
    println!(
        "steps: {} ({} accepted, {} rejected), rhs evaluations: {}",
        stats.steps, stats.accepted, stats.rejected, stats.rhs_evaluations
    );
    println!("final state: {state:?}");
    let e1 = {
        let [xr, yr, _, x, y, th] = state;
        th.cos() * (xr - x) + th.sin() * (yr - y)
    };
    println!("final along-track error e1: {e1:e}");
}
