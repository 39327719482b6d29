//! The samples a step SDP is posed on: points of the previous candidate's extended shell
//! `{1 − β ≤ V_prev ≤ γ_b (1 + β)}` along rays, guard points inside and outside it, and points
//! around the verifier's counterexamples. Deterministic (a Fibonacci sphere, stratified points
//! per ray), so a search runs the same way twice.

use nalgebra::{Matrix3, Vector3};

use crate::certificate::basis::{self, ShellCandidate};
use crate::certificate::rays::{fibonacci_direction, RayMarch};

use super::options::{RayOrigin, SamplerOptions};

/// Samples of a band ([`band_samples`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Band {
    /// Points of the extended shell `{1 − β ≤ V_prev ≤ γ_b (1 + β)}`.
    pub shell: Vec<[f64; 3]>,
    /// Points with `V_prev ≤ 1 − β` (on the inner crossing and half-way to the origin).
    pub inner: Vec<[f64; 3]>,
    /// Points with `V_prev ≥ γ_b (1 + β)` (at [`SamplerOptions::outer_guard_factors`] times
    /// the outer crossing).
    pub outer: Vec<[f64; 3]>,
    /// Where the rays start.
    pub centre: [f64; 3],
}

/// The band of `c`: directions from a Fibonacci sphere scaled by the set's extent along the
/// axes, `points_per_ray` stratified points between the first crossing of `1 − β` and of
/// `γ_b (1 + β)` (and the crossings themselves when there are two or more). Empty when `V` at
/// the rays' origin is already `≥ 1 − β`.
pub fn band_samples(c: &ShellCandidate, opts: &SamplerOptions) -> Band {
    let lo = 1.0 - opts.beta;
    let hi = c.gamma_b * (1.0 + opts.beta);
    let v = |e: &[f64; 3]| basis::v_value(c.basis, &c.p, e);
    let mut band = Band::default();
    let o = match opts.origin {
        RayOrigin::Zero => [0.0; 3],
        RayOrigin::Minimizer => v_minimizer(c),
    };
    band.centre = o;
    if v(&o) >= lo {
        return band;
    }
    let cross = |u: &[f64; 3], level: f64| RayMarch::SAMPLER.first_crossing(v, &o, u, level);
    let mut ext = [0.0f64; 3];
    for a in 0..3 {
        for sg in [-1.0, 1.0] {
            let mut u = [0.0; 3];
            u[a] = sg;
            ext[a] = ext[a].max(cross(&u, hi).unwrap_or(1.0));
        }
    }
    let k = opts.points_per_ray.max(1);
    for i in 0..opts.rays {
        let f = fibonacci_direction(i, opts.rays);
        let d = [f[0] * ext[0], f[1] * ext[1], f[2] * ext[2]];
        let at = |s: f64| [o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2]];
        let (Some(s0), Some(s1)) = (cross(&d, lo), cross(&d, hi)) else {
            continue;
        };
        // stratified, with a per-ray offset from the golden ratio
        let off = (i as f64 * 0.618_033_988_749_895).fract();
        for j in 0..k {
            let t = (j as f64 + off) / k as f64;
            band.shell.push(at(s0 + (s1 - s0) * t));
        }
        // the exact crossings too (the shell's faces)
        if k >= 2 {
            band.shell.push(at(s0));
            band.shell.push(at(s1));
        }
        for t in [0.5, 1.0] {
            band.inner.push(at(t * s0));
        }
        for &t in &opts.outer_guard_factors {
            band.outer.push(at(t * s1));
        }
    }
    band
}

/// The points around a counterexample `e` ([`SamplerOptions::cex_shells`]), clamped to the
/// verifier's region `r`.
pub fn around_counterexample(e: &[f64; 3], r: &[f64; 3], opts: &SamplerOptions) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(26 * opts.cex_shells);
    for k in 1..=opts.cex_shells {
        let d = r.map(|ra| k as f64 * opts.cex_spread * ra);
        for u in 0..27 {
            if u == 13 {
                continue;
            }
            let o = [u / 9, (u / 3) % 3, u % 3].map(|x| x as f64 - 1.0);
            out.push([0, 1, 2].map(|a| (e[a] + o[a] * d[a]).clamp(-r[a], r[a])));
        }
    }
    out
}

/// An f64 minimizer of `V` (damped Newton from 0, each step accepted only if `V` decreases;
/// a proposal for the sampler, not a claim).
pub fn v_minimizer(c: &ShellCandidate) -> [f64; 3] {
    let v = |e: &[f64; 3]| basis::v_value(c.basis, &c.p, e);
    let mut x = [0.0; 3];
    let mut vx = v(&x);
    for _ in 0..60 {
        let (_, g, h) = basis::v_hessian(c.basis, &c.p, &x);
        let hm = Matrix3::from_fn(|i, j| h[i][j]);
        let gv = Vector3::new(g[0], g[1], g[2]);
        let scale = hm.diagonal().abs().max().max(1e-12);
        let mut lam = 0.0;
        let mut moved = false;
        for _ in 0..40 {
            let m = hm + Matrix3::identity() * lam;
            if let Some(d) = m.cholesky().map(|ch| ch.solve(&(-gv))) {
                let xn = [x[0] + d[0], x[1] + d[1], x[2] + d[2]];
                let vn = v(&xn);
                if vn.is_finite() && vn < vx {
                    moved = (vx - vn) > 1e-15 * vx.abs().max(1.0);
                    x = xn;
                    vx = vn;
                    break;
                }
            }
            lam = if lam == 0.0 { 1e-6 * scale } else { lam * 4.0 };
        }
        if !moved {
            break;
        }
    }
    x
}
