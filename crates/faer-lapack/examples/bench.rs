//! Per-call cost of the routines Clarabel calls in its inner loop, at the PSD block
//! sizes it sees (4 × 4 to 10 × 10, plus 30 for scale).
//!
//! Run: `cargo run -p faer-lapack --release --example bench`

use std::ffi::{c_char, c_int};
use std::hint::black_box;
use std::time::Instant;

use faer_lapack::{dgemm_, dgesdd_, dpotrf_, dsyevr_};

fn ch(c: u8) -> c_char {
    c as c_char
}

/// Mean nanoseconds per call of `f` over enough repetitions to take ~50 ms.
fn time_ns(mut f: impl FnMut()) -> f64 {
    let mut reps = 1u64;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        let e = t.elapsed().as_secs_f64();
        if e > 0.05 {
            return e * 1e9 / reps as f64;
        }
        reps *= 4;
    }
}

fn spd(n: usize) -> Vec<f64> {
    (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            1.0 / (i + j + 1) as f64 + if i == j { 1.0 } else { 0.0 }
        })
        .collect()
}

fn main() {
    println!(
        "{:>4} {:>10} {:>10} {:>10} {:>10}   (ns per call)",
        "n", "dgemm", "dpotrf", "dsyevr N", "dgesdd S"
    );
    for n in [4usize, 6, 8, 10, 30] {
        let ni = n as c_int;
        let a0 = spd(n);
        let b = a0.clone();
        let mut c = vec![0.0; n * n];
        let gemm = time_ns(|| unsafe {
            dgemm_(
                &ch(b'N'),
                &ch(b'T'),
                &ni,
                &ni,
                &ni,
                &1.0,
                a0.as_ptr(),
                &ni,
                b.as_ptr(),
                &ni,
                &0.0,
                c.as_mut_ptr(),
                &ni,
            );
            black_box(&c);
        });
        let mut a = a0.clone();
        let mut info = 0;
        let potrf = time_ns(|| unsafe {
            a.copy_from_slice(&a0);
            dpotrf_(&ch(b'L'), &ni, a.as_mut_ptr(), &ni, &mut info);
            black_box(&a);
        });
        assert_eq!(info, 0);
        let mut w = vec![0.0; n];
        let mut z = [0.0];
        let mut isuppz = vec![0; 2 * n];
        let (mut work, mut iwork, mut m) = ([0.0], [0], 0);
        let syevr = time_ns(|| unsafe {
            dsyevr_(
                &ch(b'N'),
                &ch(b'A'),
                &ch(b'U'),
                &ni,
                a.as_mut_ptr(),
                &ni,
                &0.0,
                &0.0,
                &0,
                &0,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &ni,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &1,
                iwork.as_mut_ptr(),
                &1,
                &mut info,
            );
            black_box(&w);
        });
        assert_eq!(info, 0);
        let (mut s, mut u, mut vt) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
        let mut iw = vec![0; 8 * n];
        let gesdd = time_ns(|| unsafe {
            dgesdd_(
                &ch(b'S'),
                &ni,
                &ni,
                a.as_mut_ptr(),
                &ni,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ni,
                vt.as_mut_ptr(),
                &ni,
                work.as_mut_ptr(),
                &1,
                iw.as_mut_ptr(),
                &mut info,
            );
            black_box(&vt);
        });
        assert_eq!(info, 0);
        println!("{n:>4} {gemm:>10.0} {potrf:>10.0} {syevr:>10.0} {gesdd:>10.0}");
    }
}
