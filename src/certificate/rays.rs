//! Rays through a sublevel set, in f64: where a ray from a point first crosses a level of a
//! function, and evenly spread directions. Proposals for the searches and the region guess of
//! the verifier — never a proof (what is claimed is proven by interval arithmetic elsewhere).

/// How a ray is marched: steps from `first_step` growing by `growth` up to `max_step`, as
/// far as `reach`; the bracketing step is bisected `bisections` times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayMarch {
    /// The first step along the ray.
    pub first_step: f64,
    /// Factor by which each step grows.
    pub growth: f64,
    /// The largest step.
    pub max_step: f64,
    /// How far the ray is followed (in its parameter).
    pub reach: f64,
    /// Bisections of the bracketing step.
    pub bisections: usize,
    /// Which end of the final bracket is returned.
    pub answer: Bracket,
}

/// Which point of the final bracket a crossing is reported at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bracket {
    /// Its midpoint.
    Midpoint,
    /// Its outer end (where the function is already above the level).
    Outer,
}

impl RayMarch {
    /// The search's sampler: fine enough for band samples, as far as `|s| ≤ 20`.
    pub const SAMPLER: RayMarch = RayMarch {
        first_step: 1e-3,
        growth: 1.1,
        max_step: 0.02,
        reach: 20.0,
        bisections: 40,
        answer: Bracket::Midpoint,
    };
    /// The verifier's first guess of a region (finer steps, `|s| ≤ 10`, the outer end so the
    /// guess lies outside the set).
    pub const REGION: RayMarch = RayMarch {
        first_step: 1e-3,
        growth: 1.05,
        max_step: 0.01,
        reach: 10.0,
        bisections: 30,
        answer: Bracket::Outer,
    };

    /// The first `s > 0` where `v(origin + s·dir) > level`, or `None` within the reach.
    pub fn first_crossing(
        &self,
        v: impl Fn(&[f64; 3]) -> f64,
        origin: &[f64; 3],
        dir: &[f64; 3],
        level: f64,
    ) -> Option<f64> {
        let at = |s: f64| {
            [
                origin[0] + s * dir[0],
                origin[1] + s * dir[1],
                origin[2] + s * dir[2],
            ]
        };
        let (mut a, mut h) = (0.0, self.first_step);
        while a < self.reach {
            let b = a + h;
            if v(&at(b)) > level {
                let (mut l, mut r) = (a, b);
                for _ in 0..self.bisections {
                    let m = 0.5 * (l + r);
                    if v(&at(m)) > level {
                        r = m;
                    } else {
                        l = m;
                    }
                }
                return Some(match self.answer {
                    Bracket::Midpoint => 0.5 * (l + r),
                    Bracket::Outer => r,
                });
            }
            a = b;
            h = (h * self.growth).min(self.max_step);
        }
        None
    }
}

/// Direction `i` of `n` on a Fibonacci sphere (unit vectors spread evenly, deterministic).
pub fn fibonacci_direction(i: usize, n: usize) -> [f64; 3] {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
    let rad = (1.0 - y * y).sqrt();
    let t = golden * i as f64;
    [rad * t.cos(), y, rad * t.sin()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crossing_of_a_ball_is_its_radius_from_either_end_of_the_bracket() {
        let v = |e: &[f64; 3]| e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        let d = fibonacci_direction(7, 50);
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        assert!((n - 1.0).abs() < 1e-15);
        let s = RayMarch::SAMPLER
            .first_crossing(v, &[0.0; 3], &d, 0.25)
            .unwrap();
        assert!((s - 0.5).abs() < 1e-9, "{s}");
        let r = RayMarch::REGION
            .first_crossing(v, &[0.0; 3], &d, 0.25)
            .unwrap();
        // the outer end: V is above the level there
        assert!(r >= 0.5 && r - 0.5 < 1e-7, "{r}");
        // from an offset origin; and a level never crossed within the reach
        let s = RayMarch::SAMPLER
            .first_crossing(v, &[0.1, 0.0, 0.0], &[1.0, 0.0, 0.0], 0.25)
            .unwrap();
        assert!((s - 0.4).abs() < 1e-9, "{s}");
        assert!(RayMarch::REGION
            .first_crossing(v, &[0.0; 3], &d, 1e3)
            .is_none());
    }
}
