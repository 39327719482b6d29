//! Benchmark of the in-house DOP853 on the closed-loop robot model (6 states, 800 s,
//! rtol = atol = 1e-12). Run with `cargo run --release --example bench_ode`.
//!
//! The model is a self-contained copy of the tracking loop (the real one lives in
//! `slipcert::model`): reference (x_ref, y_ref, th_ref) driven by v_ref = 0.6, w_ref = 0;
//! robot (x, y, th) with lateral slip sigma = 0.1 under the Fierro–Lewis law with
//! k1 = 1, k2 = 22, k3 = 0.8. Target: ≤ 3 ms per integration (SciPy's DOP853: ~120 ms,
//! ~15,000 right-hand-side evaluations).

use std::alloc::{GlobalAlloc, Layout, System as SystemAllocator};
use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use slipcert::ode::{Dop853, Options, Stats, System};

/// Counts heap allocations, to check that an integration makes none.
struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { SystemAllocator.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { SystemAllocator.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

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

/// One 800 s integration; with a grid, the observer keeps the largest |e2| seen on it.
fn run(solver: &mut Dop853<6>, grid: &[f64]) -> ([f64; 6], Stats, f64) {
    let mut robot = Robot {
        v_ref: 0.6,
        w_ref: 0.0,
        sigma: 0.1,
    };
    let mut state = [0.0, 0.0, 0.0, 0.5, -0.75, -std::f64::consts::FRAC_PI_6];
    let mut max_e2 = 0.0f64;
    let stats = solver
        .integrate(&mut robot, 0.0, 800.0, &mut state, grid, |_, s| {
            let e2 = -s[5].sin() * (s[0] - s[3]) + s[5].cos() * (s[1] - s[4]);
            max_e2 = max_e2.max(e2.abs());
        })
        .expect("the robot model integrates");
    (state, stats, max_e2)
}

/// Times `REPETITIONS` runs and prints min / median / max.
fn time(label: &str, solver: &mut Dop853<6>, grid: &[f64]) -> Stats {
    const REPETITIONS: usize = 200;
    let mut times: Vec<Duration> = (0..REPETITIONS)
        .map(|_| {
            let start = Instant::now();
            black_box(run(black_box(&mut *solver), black_box(grid)));
            start.elapsed()
        })
        .collect();
    times.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let (_, stats, _) = run(solver, grid);
    println!("{label} ({REPETITIONS} repetitions)");
    println!(
        "  time: min {:.3} ms, median {:.3} ms, max {:.3} ms",
        ms(times[0]),
        ms(times[REPETITIONS / 2]),
        ms(times[REPETITIONS - 1])
    );
    println!(
        "  steps: {} ({} accepted, {} rejected), rhs evaluations: {}",
        stats.steps, stats.accepted, stats.rejected, stats.rhs_evaluations
    );
    stats
}

fn main() {
    let grid: Vec<f64> = (0..=8000).map(|i| i as f64 * 0.1).collect();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut solver = Dop853::<6>::new(Options::default()).expect("default options are valid");
    let (state, _, _) = run(&mut solver, &[]);
    let (_, _, max_e2) = run(&mut solver, &grid);
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(allocations, 0, "Dop853::new + integrate must not allocate");

    println!("DOP853, robot model, 800 s, rtol = atol = 1e-12");
    time("no output grid", &mut solver, &[]);
    time(
        "dense output on a 0.1 s grid (8001 times)",
        &mut solver,
        &grid,
    );
    println!("heap allocations in new + 2 integrations: {allocations}");
    println!("final state: {state:?}");
    println!("max |e2| on the grid: {max_e2:e}");
}
