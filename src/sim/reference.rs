//! Reference inputs `(v_ref, ω_ref)(t)` of the reference unicycle (3).

use std::f64::consts::PI;

use super::slip::{next_multiple, splitmix_unit};
use super::{check_finite, SimError};

/// The breakpoints of the paper's reference (18), in seconds.
pub const PAPER18_BREAKPOINTS: [f64; 8] = [5.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0];

/// Reference inputs as functions of time.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceProfile {
    /// The paper's (18) (adapted from Kanayama et al. 1990): speed-up, straight, slow-down,
    /// four turns, speed-up, then straight at `v_ref = 0.6` for `t ≥ 50 s`. Pieces are half-open
    /// `[a, b)` (the paper's "5 s < t < 20 s" read as `[5, 20)`; (18) is continuous there anyway).
    Paper18,
    /// Constant inputs `v_ref = v > 0`, `ω_ref = omega`.
    Constant {
        /// Forward speed (m/s), `v > 0`.
        v: f64,
        /// Angular speed (rad/s).
        omega: f64,
    },
    /// Piecewise-linear interpolation of a validated table (e.g. a CSV `t,v_ref,omega_ref`).
    Table(TableProfile),
    /// Seeded random, constant on `[k·dwell, (k+1)·dwell)`: with `u_j` =
    /// [`splitmix_unit`]`(seed, j)`, `v_ref` is the lower bound of `v` when `u_{4k} < ¼`, the
    /// upper when `u_{4k} < ½`, else `lo + (hi − lo)·u_{4k+2}`; `ω_ref` the same from
    /// `u_{4k+1}`, `u_{4k+3}` and `omega`.
    RandomPiecewise {
        /// Seed of the generator.
        seed: u64,
        /// Length of each constant piece (s), `> 0`.
        dwell: f64,
        /// Range `[lo, hi]` of `v_ref`, `0 < lo ≤ hi`.
        v: [f64; 2],
        /// Range `[lo, hi]` of `ω_ref`, `lo ≤ hi`.
        omega: [f64; 2],
    },
}

/// A validated table of knots `(t_i, v_i, ω_i)`: at least two rows, times finite and strictly
/// increasing, all values finite, every `v_i > 0`. Between knots the inputs are linear; before
/// the first and after the last knot they hold the end values.
#[derive(Debug, Clone, PartialEq)]
pub struct TableProfile {
    t: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
}

impl TableProfile {
    /// Validates the knots. `line_of(i)` is not known here, so messages count rows from 1.
    pub fn new(t: Vec<f64>, v: Vec<f64>, w: Vec<f64>) -> Result<Self, SimError> {
        let lines: Vec<usize> = (1..=t.len()).collect();
        Self::with_lines(t, v, w, &lines)
    }

    fn with_lines(
        t: Vec<f64>,
        v: Vec<f64>,
        w: Vec<f64>,
        lines: &[usize],
    ) -> Result<Self, SimError> {
        if t.len() != v.len() || t.len() != w.len() {
            return Err(SimError::Table {
                line: 0,
                message: format!(
                    "columns differ in length ({}, {}, {})",
                    t.len(),
                    v.len(),
                    w.len()
                ),
            });
        }
        if t.len() < 2 {
            return Err(SimError::Table {
                line: 0,
                message: format!("{} data rows; at least 2 are needed", t.len()),
            });
        }
        for i in 0..t.len() {
            let line = lines[i];
            for (name, x) in [("t", t[i]), ("v_ref", v[i]), ("omega_ref", w[i])] {
                if !x.is_finite() {
                    return Err(SimError::Table {
                        line,
                        message: format!("{name} = {x} is not a finite number"),
                    });
                }
            }
            if v[i] <= 0.0 {
                return Err(SimError::Table {
                    line,
                    message: format!("v_ref = {} violates the rule v_ref > 0", v[i]),
                });
            }
            if i > 0 && t[i] <= t[i - 1] {
                return Err(SimError::Table {
                    line,
                    message: format!(
                        "t = {} is not after the previous t = {} (times must increase strictly)",
                        t[i],
                        t[i - 1]
                    ),
                });
            }
        }
        Ok(TableProfile { t, v, w })
    }

    /// Parses CSV text with three columns `t,v_ref,omega_ref`. Blank lines and lines starting
    /// with `#` are skipped; a first row `t,v_ref,omega_ref` (any case, spaces allowed) is a header.
    /// Errors name the 1-based line and the rule.
    pub fn parse_csv(text: &str) -> Result<Self, SimError> {
        let (mut t, mut v, mut w, mut lines) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut seen_row = false;
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let s = raw.trim();
            if s.is_empty() || s.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = s.split(',').map(str::trim).collect();
            if !seen_row {
                seen_row = true;
                let lower: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
                if lower == ["t", "v_ref", "omega_ref"] {
                    continue;
                }
            }
            if fields.len() != 3 {
                return Err(SimError::Table {
                    line,
                    message: format!("{} fields; expected 3 (t,v_ref,omega_ref)", fields.len()),
                });
            }
            let mut nums = [0.0; 3];
            for (k, (f, name)) in fields.iter().zip(["t", "v_ref", "omega_ref"]).enumerate() {
                nums[k] = f.parse::<f64>().map_err(|_| SimError::Table {
                    line,
                    message: format!("{name} = {f:?} is not a number"),
                })?;
            }
            t.push(nums[0]);
            v.push(nums[1]);
            w.push(nums[2]);
            lines.push(line);
        }
        Self::with_lines(t, v, w, &lines)
    }

    /// The knot times (strictly increasing).
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Index `i` of the interval `[t_i, t_{i+1})` holding `hint` (clamped to the first/last).
    fn interval(&self, hint: f64) -> usize {
        let k = self.t.partition_point(|&x| x <= hint);
        k.saturating_sub(1).min(self.t.len() - 2)
    }

    fn eval_on_piece(&self, t: f64, hint: f64) -> (f64, f64) {
        let n = self.t.len();
        if hint < self.t[0] {
            return (self.v[0], self.w[0]);
        }
        if hint >= self.t[n - 1] {
            return (self.v[n - 1], self.w[n - 1]);
        }
        let i = self.interval(hint);
        let s = (t - self.t[i]) / (self.t[i + 1] - self.t[i]);
        (
            self.v[i] + s * (self.v[i + 1] - self.v[i]),
            self.w[i] + s * (self.w[i + 1] - self.w[i]),
        )
    }
}

fn paper18_piece(hint: f64) -> usize {
    PAPER18_BREAKPOINTS.partition_point(|&b| b <= hint)
}

fn paper18(t: f64, piece: usize) -> (f64, f64) {
    let slow = |sign: f64| 0.1 + 0.25 * (1.0 + sign * (PI * t / 5.0).cos());
    let bump = 1.0 - (2.0 * PI * t / 5.0).cos();
    match piece {
        0 => (slow(-1.0), 0.0),
        1 | 8 => (0.6, 0.0),
        2 | 7 => (slow(1.0), 0.0),
        3 | 5 => (0.1 + 0.15 * PI * bump, -0.1 * PI * bump),
        _ => (0.1 + 0.15 * PI * bump, 0.1 * PI * bump),
    }
}

impl ReferenceProfile {
    /// `(v_ref, ω_ref)` at time `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        self.eval_on_piece(t, t)
    }

    /// `(v_ref, ω_ref)` at `t` using the formula of the piece that contains `hint`. Inside one
    /// integration segment the simulator passes the segment's midpoint, so that a stage evaluated
    /// exactly at the segment's right end still uses that segment's formula.
    pub fn eval_on_piece(&self, t: f64, hint: f64) -> (f64, f64) {
        match self {
            ReferenceProfile::Paper18 => paper18(t, paper18_piece(hint)),
            ReferenceProfile::Table(tab) => tab.eval_on_piece(t, hint),
            ReferenceProfile::Constant { .. } | ReferenceProfile::RandomPiecewise { .. } => {
                self.piece_value(hint).expect("piecewise constant")
            }
        }
    }

    /// The inputs of a profile that is constant between its breakpoints, on the piece holding
    /// `hint`; `None` for profiles that vary in time.
    pub fn piece_value(&self, hint: f64) -> Option<(f64, f64)> {
        match *self {
            ReferenceProfile::Constant { v, omega } => Some((v, omega)),
            ReferenceProfile::RandomPiecewise {
                seed,
                dwell,
                v,
                omega,
            } => {
                let k = (hint / dwell).floor().max(0.0) as u64;
                let pick = |[lo, hi]: [f64; 2], j: u64| {
                    let u = splitmix_unit(seed, 4 * k + j);
                    if u < 0.25 {
                        lo
                    } else if u < 0.5 {
                        hi
                    } else {
                        lo + (hi - lo) * splitmix_unit(seed, 4 * k + j + 2)
                    }
                };
                Some((pick(v, 0), pick(omega, 1)))
            }
            ReferenceProfile::Paper18 | ReferenceProfile::Table(_) => None,
        }
    }

    /// The first time after `t` where the inputs or their derivatives may jump (`+∞` if
    /// none); always `> t`.
    pub fn next_breakpoint(&self, t: f64) -> f64 {
        let first_after = |knots: &[f64]| {
            let i = knots.partition_point(|&b| b <= t);
            knots.get(i).copied().unwrap_or(f64::INFINITY)
        };
        match self {
            ReferenceProfile::Paper18 => first_after(&PAPER18_BREAKPOINTS),
            ReferenceProfile::Constant { .. } => f64::INFINITY,
            ReferenceProfile::Table(tab) => first_after(&tab.t),
            ReferenceProfile::RandomPiecewise { dwell, .. } => next_multiple(t, *dwell),
        }
    }

    /// The times in the open interval `(t0, t1)` where the inputs or their derivatives jump,
    /// sorted increasing (the chain of [`ReferenceProfile::next_breakpoint`] from `t0`).
    pub fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = self.next_breakpoint(t0);
        while t < t1 {
            out.push(t);
            t = self.next_breakpoint(t);
        }
        out
    }

    /// Exact bounds over `[t0, t1]`: `(min v_ref, max v_ref, max |ω_ref|)`. Exact because each
    /// piece is monotone between the candidate points used (endpoints, breakpoints, and for (18)
    /// the extremes of its cosines at multiples of 2.5 s).
    pub fn bounds(&self, t0: f64, t1: f64) -> (f64, f64, f64) {
        let mut cand = vec![t0, t1];
        cand.extend(self.breakpoints(t0, t1));
        if let ReferenceProfile::Paper18 = self {
            let mut k = (t0 / 2.5).ceil().max(0.0);
            while k * 2.5 <= t1.min(50.0) {
                cand.push(k * 2.5);
                k += 1.0;
            }
        }
        let (mut vmin, mut vmax, mut wmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for &c in &cand {
            // Both one-sided values at a breakpoint (the table and (18) are continuous, but be safe).
            for hint in [c, (c - 1e-9).max(t0)] {
                let (v, w) = self.eval_on_piece(c, hint);
                vmin = vmin.min(v);
                vmax = vmax.max(v);
                wmax = wmax.max(w.abs());
            }
        }
        (vmin, vmax, wmax)
    }

    /// Checks the rules of the variant (`Constant`: `v > 0` and finite; tables are validated
    /// when built).
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            ReferenceProfile::Constant { v, omega } => {
                super::check_rule("v_ref", *v, *v > 0.0, "v_ref > 0")?;
                check_finite("omega_ref", *omega)?;
            }
            ReferenceProfile::RandomPiecewise {
                dwell, v, omega, ..
            } => {
                super::check_rule("reference dwell", *dwell, *dwell > 0.0, "dwell > 0")?;
                super::check_rule("v_ref lower", v[0], v[0] > 0.0, "0 < lo <= hi")?;
                super::check_rule("v_ref upper", v[1], v[1] >= v[0], "0 < lo <= hi")?;
                check_finite("omega_ref lower", omega[0])?;
                super::check_rule(
                    "omega_ref upper",
                    omega[1],
                    omega[1] >= omega[0],
                    "lo <= hi",
                )?;
            }
            ReferenceProfile::Paper18 | ReferenceProfile::Table(_) => {}
        }
        Ok(())
    }

    /// A short name for reports, e.g. `paper (18)` or `const v=0.3 omega=0`.
    pub fn describe(&self) -> String {
        match self {
            ReferenceProfile::Paper18 => "paper (18)".to_string(),
            ReferenceProfile::Constant { v, omega } => format!("const v_ref={v} omega_ref={omega}"),
            ReferenceProfile::RandomPiecewise {
                seed,
                dwell,
                v,
                omega,
            } => format!(
                "random piecewise v_ref in [{}, {}], omega_ref in [{}, {}], dwell {dwell} s, seed {seed}",
                v[0], v[1], omega[0], omega[1]
            ),
            ReferenceProfile::Table(tab) => format!(
                "table ({} knots, t in [{}, {}])",
                tab.t.len(),
                tab.t[0],
                tab.t[tab.t.len() - 1]
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper18_values_at_sample_points() {
        let r = ReferenceProfile::Paper18;
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-15;
        assert!(close(r.eval(0.0), (0.1, 0.0)));
        assert!(close(r.eval(2.5), (0.35, 0.0)));
        assert!(close(r.eval(10.0), (0.6, 0.0)));
        assert!(close(r.eval(22.5), (0.35, 0.0)));
        // Turn peaks at 27.5, 32.5, 37.5, 42.5 s: v = 0.1 + 0.3π, |ω| = 0.2π, signs − + − +.
        let vpk = 0.1 + 0.3 * PI;
        for (t, s) in [(27.5, -1.0), (32.5, 1.0), (37.5, -1.0), (42.5, 1.0)] {
            let (v, w) = r.eval(t);
            assert!(
                (v - vpk).abs() < 1e-14 && (w - s * 0.2 * PI).abs() < 1e-14,
                "t = {t}"
            );
        }
        assert!(close(r.eval(47.5), (0.35, 0.0)));
        assert!(close(r.eval(50.0), (0.6, 0.0)));
        assert!(close(r.eval(799.0), (0.6, 0.0)));
    }

    #[test]
    fn random_reference_is_seeded_piecewise_and_inside_its_ranges() {
        let r = ReferenceProfile::RandomPiecewise {
            seed: 9,
            dwell: 2.5,
            v: [0.1, 0.6],
            omega: [-0.7, 0.7],
        };
        r.validate().unwrap();
        assert_eq!(r.breakpoints(0.0, 10.0), vec![2.5, 5.0, 7.5]);
        assert_eq!(r.next_breakpoint(5.0), 7.5);
        let mut at_bounds = 0;
        for k in 0..400 {
            let (v, w) = r.eval(2.5 * k as f64 + 1.0);
            assert_eq!(r.eval(2.5 * k as f64 + 2.0), (v, w), "constant on a piece");
            assert!((0.1..=0.6).contains(&v) && (-0.7..=0.7).contains(&w));
            at_bounds += (v == 0.1 || v == 0.6) as usize;
        }
        // Half the pieces sit at a bound of v_ref.
        assert!((150..250).contains(&at_bounds), "{at_bounds}");
        let bad = ReferenceProfile::RandomPiecewise {
            seed: 9,
            dwell: 2.5,
            v: [0.0, 0.6],
            omega: [-0.7, 0.7],
        };
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "v_ref lower = 0 violates the rule 0 < lo <= hi"
        );
    }

    #[test]
    fn paper18_is_continuous_at_its_breakpoints() {
        let r = ReferenceProfile::Paper18;
        for &b in &PAPER18_BREAKPOINTS {
            let left = r.eval_on_piece(b, b - 0.5);
            let right = r.eval_on_piece(b, b + 0.5);
            assert!((left.0 - right.0).abs() < 1e-14, "v jumps at {b}");
            assert!((left.1 - right.1).abs() < 1e-14, "omega jumps at {b}");
        }
        assert_eq!(r.breakpoints(0.0, 800.0), PAPER18_BREAKPOINTS.to_vec());
        assert_eq!(r.breakpoints(20.0, 35.0), vec![25.0, 30.0]);
    }

    #[test]
    fn paper18_bounds_are_the_design_notes_box() {
        let (vmin, vmax, wmax) = ReferenceProfile::Paper18.bounds(0.0, 800.0);
        assert!((vmin - 0.1).abs() < 1e-15);
        assert!((vmax - (0.1 + 0.3 * PI)).abs() < 1e-14);
        assert!((wmax - 0.2 * PI).abs() < 1e-14);
        let (vmin, vmax, wmax) = ReferenceProfile::Paper18.bounds(50.0, 800.0);
        assert_eq!((vmin, vmax, wmax), (0.6, 0.6, 0.0));
    }

    #[test]
    fn table_interpolates_and_holds_ends() {
        let tab = TableProfile::parse_csv(
            "t,v_ref,omega_ref\n0,0.2,0\n10,0.4,1\n# comment\n\n20,0.4,-1\n",
        )
        .unwrap();
        let r = ReferenceProfile::Table(tab);
        assert_eq!(r.eval(5.0), (0.30000000000000004, 0.5));
        assert_eq!(r.eval(15.0), (0.4, 0.0));
        assert_eq!(r.eval(-1.0), (0.2, 0.0));
        assert_eq!(r.eval(30.0), (0.4, -1.0));
        assert_eq!(r.breakpoints(0.0, 20.0), vec![10.0]);
        // On the piece [0, 10) evaluated at its right end: that piece's line, reaching the knot.
        assert_eq!(r.eval_on_piece(10.0, 5.0), (0.4, 1.0));
        assert_eq!(r.bounds(0.0, 20.0), (0.2, 0.4, 1.0));
    }

    #[test]
    fn csv_validation_names_line_and_rule() {
        let msg = |s: &str| TableProfile::parse_csv(s).unwrap_err().to_string();
        assert_eq!(
            msg("0,0.2,0\n1,0.3\n"),
            "reference table line 2: 2 fields; expected 3 (t,v_ref,omega_ref)"
        );
        assert_eq!(
            msg("0,0.2,0\n1,abc,0\n"),
            "reference table line 2: v_ref = \"abc\" is not a number"
        );
        assert_eq!(
            msg("0,0.2,0\n1,NaN,0\n"),
            "reference table line 2: v_ref = NaN is not a finite number"
        );
        assert_eq!(
            msg("0,0.2,0\n1,0,0\n"),
            "reference table line 2: v_ref = 0 violates the rule v_ref > 0"
        );
        assert_eq!(
            msg("t,v_ref,omega_ref\n0,0.2,0\n2,0.3,0\n1,0.3,0\n"),
            "reference table line 4: t = 1 is not after the previous t = 2 (times must increase strictly)"
        );
        assert_eq!(
            msg("0,0.2,0\n"),
            "reference table line 0: 1 data rows; at least 2 are needed"
        );
        assert_eq!(
            msg(""),
            "reference table line 0: 0 data rows; at least 2 are needed"
        );
    }

    #[test]
    fn a_constant_reference_needs_a_positive_finite_speed() {
        assert!(ReferenceProfile::Constant { v: 0.3, omega: 0.0 }
            .validate()
            .is_ok());
        assert_eq!(
            ReferenceProfile::Constant {
                v: -0.3,
                omega: 0.0
            }
            .validate()
            .unwrap_err()
            .to_string(),
            "v_ref = -0.3 violates the rule v_ref > 0"
        );
        assert!(ReferenceProfile::Constant {
            v: 0.3,
            omega: f64::NAN
        }
        .validate()
        .is_err());
    }
}
