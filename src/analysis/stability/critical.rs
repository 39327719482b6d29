//! The stability boundary along one parameter: the value where the largest real part of the
//! forward equilibrium's eigenvalues changes sign.
//!
//! The largest real part `m(p)` is evaluated on a uniform scan of `[lo, hi]`
//! ([`CriticalSearch::scan`] cells); every cell whose ends have opposite signs is bisected
//! until the bracket is two adjacent floats apart or `m` is exactly 0 (at most 200 halvings).
//! Sign changes closer together than one scan cell can be missed; the scan is the resolution.
//! At the crossing the eigenvalues with the largest real part are reported: a complex pair
//! (`±iω`: a Hopf point, the birth of an oscillation with period `2π/ω`) or one real eigenvalue.

use nalgebra::Complex;
use serde::{Deserialize, Serialize, Serializer};

use super::behaviour::{simulate_near, BehaviourConfig, SimulatedBehaviour};
use super::StabilityError;
use crate::analysis::equilibrium::{straight_line, MARGINAL};
use crate::model::{Gains, InvalidValue};

/// The parameter that varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// The slip σ, at fixed `v_ref`.
    Sigma,
    /// The reference speed `v_ref`, at fixed σ.
    #[serde(rename = "vref")]
    VRef,
}

impl Parameter {
    /// `sigma` or `vref` (as on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Sigma => "sigma",
            Parameter::VRef => "vref",
        }
    }
}

/// What to search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalSearch {
    /// The varying parameter.
    pub parameter: Parameter,
    /// The value of the other one (`v_ref` when σ varies, σ when `v_ref` varies).
    pub fixed: f64,
    /// Lower end of the scanned interval.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Number of scan cells (≥ 1).
    pub scan: usize,
}

impl CriticalSearch {
    /// Default scanned interval for `parameter`: σ ∈ [0, 5], `v_ref` ∈ [0.01, 5].
    pub fn default_range(parameter: Parameter) -> (f64, f64) {
        match parameter {
            Parameter::Sigma => (0.0, 5.0),
            Parameter::VRef => (0.01, 5.0),
        }
    }

    /// The search of `parameter` at `fixed` over the default range with 500 scan cells.
    pub fn new(parameter: Parameter, fixed: f64) -> Self {
        let (lo, hi) = Self::default_range(parameter);
        CriticalSearch {
            parameter,
            fixed,
            lo,
            hi,
            scan: 500,
        }
    }

    /// `(v_ref, σ)` at parameter value `p`.
    pub fn point(&self, p: f64) -> (f64, f64) {
        match self.parameter {
            Parameter::Sigma => (self.fixed, p),
            Parameter::VRef => (p, self.fixed),
        }
    }

    fn validate(&self) -> Result<(), InvalidValue> {
        for (name, v) in [("lo", self.lo), ("hi", self.hi), ("fixed", self.fixed)] {
            if !v.is_finite() {
                return Err(InvalidValue::not_finite(name, v));
            }
        }
        if self.hi <= self.lo {
            return Err(InvalidValue::new("hi", self.hi, "lo < hi"));
        }
        match self.parameter {
            Parameter::Sigma if self.fixed <= 0.0 => {
                return Err(InvalidValue::new("v_ref", self.fixed, "v_ref > 0"))
            }
            Parameter::VRef if self.lo <= 0.0 => {
                return Err(InvalidValue::new(
                    "lo",
                    self.lo,
                    "v_ref range inside v_ref > 0",
                ))
            }
            _ => {}
        }
        if self.scan == 0 || self.scan > 1_000_000 {
            return Err(InvalidValue::new(
                "scan",
                self.scan as f64,
                "1 <= scan <= 1000000",
            ));
        }
        Ok(())
    }
}

/// A complex number serialized as `[re, im]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eigenvalue(pub Complex<f64>);

impl Serialize for Eigenvalue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        [self.0.re, self.0.im].serialize(s)
    }
}

/// How the equilibrium changes at a crossing, going up in the parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Stable below, unstable above.
    LosesStability,
    /// Unstable below, stable above.
    GainsStability,
}

/// One sign change of the largest real part.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// The parameter value (midpoint of the final bracket).
    pub value: f64,
    /// The final bracket `[below, above]`.
    pub bracket: [f64; 2],
    /// Which way.
    pub direction: Direction,
    /// The eigenvalue(s) crossing the imaginary axis: a conjugate pair (positive imaginary
    /// part first) or one real eigenvalue.
    pub crossing_eigenvalues: Vec<Eigenvalue>,
    /// All three eigenvalues at `value`, by decreasing real part.
    pub eigenvalues: [Eigenvalue; 3],
    /// A complex pair crosses: a Hopf point.
    pub hopf: bool,
    /// `|Im λ|` of the pair (rad/s) for a Hopf point.
    pub frequency: Option<f64>,
    /// `2π/|Im λ|` (s) for a Hopf point: the period of the oscillation born there.
    pub period: Option<f64>,
}

/// The result of [`critical`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriticalReport {
    /// The varying parameter.
    pub parameter: Parameter,
    /// The fixed `v_ref` (σ varies) or σ (`v_ref` varies).
    pub fixed: f64,
    /// The scanned interval.
    pub range: [f64; 2],
    /// Scan cells.
    pub scan: usize,
    /// Whether the equilibrium is stable at the lower end.
    pub stable_at_lo: bool,
    /// Every crossing found, by increasing value.
    pub crossings: Vec<Crossing>,
    /// The first crossing where stability is lost (`None`: none in the range).
    pub critical: Option<Crossing>,
}

/// The largest real part at `(v_ref, σ)` (forward equilibrium).
pub fn max_real_part(gains: &Gains, v_ref: f64, sigma: f64) -> Result<f64, StabilityError> {
    Ok(straight_line(gains, v_ref, sigma)?.max_real_part())
}

/// Bisects a sign change of the largest real part between `a` (`m(a) = ma`) and `b`.
pub(crate) fn bisect(
    m: &impl Fn(f64) -> Result<f64, StabilityError>,
    mut a: f64,
    mut ma: f64,
    mut b: f64,
) -> Result<(f64, f64), StabilityError> {
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        let inside = (a < mid && mid < b) || (b < mid && mid < a);
        if !inside {
            break;
        }
        let mm = m(mid)?;
        if mm == 0.0 {
            return Ok((mid, mid));
        }
        if (mm > 0.0) == (ma > 0.0) {
            a = mid;
            ma = mm;
        } else {
            b = mid;
        }
    }
    Ok((a, b))
}

/// The crossing record at a bisected bracket `[a, b]` (`a` below `b`).
pub(crate) fn crossing_at(
    gains: &Gains,
    search: &CriticalSearch,
    a: f64,
    b: f64,
    direction: Direction,
) -> Result<Crossing, StabilityError> {
    let value = 0.5 * (a + b);
    let (v, s) = search.point(value);
    let q = straight_line(gains, v, s)?;
    let ev = q.eigenvalues;
    // the eigenvalue(s) nearest the imaginary axis
    let near = ev
        .iter()
        .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
        .copied()
        .expect("three eigenvalues");
    let hopf = near.im.abs() > MARGINAL;
    let crossing_eigenvalues = if hopf {
        let w = near.im.abs();
        vec![
            Eigenvalue(Complex::new(near.re, w)),
            Eigenvalue(Complex::new(near.re, -w)),
        ]
    } else {
        vec![Eigenvalue(near)]
    };
    let frequency = hopf.then_some(near.im.abs());
    Ok(Crossing {
        value,
        bracket: [a, b],
        direction,
        crossing_eigenvalues,
        eigenvalues: ev.map(Eigenvalue),
        hopf,
        frequency,
        period: frequency.map(|w| 2.0 * std::f64::consts::PI / w),
    })
}

/// Every sign change of the largest real part along `search` (module docs).
pub fn critical(gains: &Gains, search: &CriticalSearch) -> Result<CriticalReport, StabilityError> {
    search.validate()?;
    let m = |p: f64| {
        let (v, s) = search.point(p);
        max_real_part(gains, v, s)
    };
    let n = search.scan;
    let at = |i: usize| {
        if i == n {
            search.hi
        } else {
            search.lo + (search.hi - search.lo) * i as f64 / n as f64
        }
    };
    let mut crossings = Vec::new();
    let mut pa = at(0);
    let mut ma = m(pa)?;
    let stable_at_lo = ma < 0.0;
    for i in 1..=n {
        let pb = at(i);
        let mb = m(pb)?;
        if (ma < 0.0) != (mb < 0.0) {
            let (a, b) = bisect(&m, pa, ma, pb)?;
            let (a, b) = (a.min(b), a.max(b));
            let direction = if ma < 0.0 {
                Direction::LosesStability
            } else {
                Direction::GainsStability
            };
            crossings.push(crossing_at(gains, search, a, b, direction)?);
        }
        pa = pb;
        ma = mb;
    }
    let critical = crossings
        .iter()
        .find(|c| c.direction == Direction::LosesStability)
        .cloned();
    Ok(CriticalReport {
        parameter: search.parameter,
        fixed: search.fixed,
        range: [search.lo, search.hi],
        scan: n,
        stable_at_lo,
        crossings,
        critical,
    })
}

/// A simulation on either side of a crossing ([`confirm`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SideCheck {
    /// The parameter value simulated.
    pub value: f64,
    /// Whether the linearization is stable there.
    pub stable: bool,
    /// What the simulator does there.
    pub simulated: SimulatedBehaviour,
}

/// The simulator's confirmation of a crossing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Confirmation {
    /// Relative offset of the two simulated values from the crossing.
    pub offset: f64,
    /// At `value·(1 − offset)`.
    pub below: SideCheck,
    /// At `value·(1 + offset)`.
    pub above: SideCheck,
    /// On the stable side the robot settles (or is still approaching), on the unstable side
    /// it does not: the simulation agrees with the linear analysis.
    pub confirmed: bool,
}

/// Simulates ([`simulate_near`]) the forward equilibrium at `value·(1 ∓ offset)` on either
/// side of `crossing`. Rules: `0 < offset < 1`.
pub fn confirm(
    gains: &Gains,
    search: &CriticalSearch,
    crossing: &Crossing,
    offset: f64,
    cfg: &BehaviourConfig,
) -> Result<Confirmation, StabilityError> {
    if !(offset > 0.0 && offset < 1.0) {
        return Err(InvalidValue::new("offset", offset, "0 < offset < 1").into());
    }
    let side = |p: f64| -> Result<SideCheck, StabilityError> {
        let (v, s) = search.point(p);
        let q = straight_line(gains, v, s)?;
        Ok(SideCheck {
            value: p,
            stable: q.stability.is_stable(),
            simulated: simulate_near(gains, &q, cfg)?,
        })
    };
    let (below, above) = rayon::join(
        || side(crossing.value * (1.0 - offset)),
        || side(crossing.value * (1.0 + offset)),
    );
    let (below, above) = (below?, above?);
    let agrees = |c: &SideCheck| c.stable == c.simulated.behaviour.settling();
    let confirmed = below.stable != above.stable && agrees(&below) && agrees(&above);
    Ok(Confirmation {
        offset,
        below,
        above,
        confirmed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_gains_lose_stability_through_a_hopf_pair() {
        let r = critical(&Gains::PAPER, &CriticalSearch::new(Parameter::Sigma, 0.6)).unwrap();
        assert!(r.stable_at_lo);
        let c = r.critical.clone().unwrap();
        // simulation II is stable, III unstable
        assert!(0.1 < c.value && c.value < 0.5, "{}", c.value);
        assert!(c.hopf && c.frequency.unwrap() > 1.0);
        assert_eq!(c.crossing_eigenvalues.len(), 2);
        assert!(c.crossing_eigenvalues[0].0.re.abs() < 1e-12);
        // the bracket is as narrow as floats allow and straddles the sign change
        assert!(c.bracket[1] - c.bracket[0] <= 4.0 * f64::EPSILON * c.value);
        let lo = max_real_part(&Gains::PAPER, 0.6, c.bracket[0]).unwrap();
        let hi = max_real_part(&Gains::PAPER, 0.6, c.bracket[1]).unwrap();
        assert!(lo <= 0.0 && hi >= 0.0 && lo < hi, "{lo} {hi}");
        // the same boundary seen along v_ref at this σ: (0.6, σ_c) is on it
        let mut s = CriticalSearch::new(Parameter::VRef, c.value);
        s.lo = 0.3;
        s.hi = 0.9;
        let v = critical(&Gains::PAPER, &s).unwrap().critical.unwrap();
        assert!((v.value - 0.6).abs() < 1e-9, "{}", v.value);
    }

    #[test]
    fn the_critical_points_of_the_paper_to_six_digits_confirmed_by_simulation() {
        // σ_c at v_ref = 0.6 (between II and III), v_ref,c at σ = 0.5 (between V and III)
        for (parameter, fixed, want) in [
            (Parameter::Sigma, 0.6, 0.423397),
            (Parameter::VRef, 0.5, 0.492466),
        ] {
            let search = CriticalSearch::new(parameter, fixed);
            let c = critical(&Gains::PAPER, &search).unwrap().critical.unwrap();
            assert_eq!(format!("{:.6}", c.value), format!("{want:.6}"));
            let cfg = BehaviourConfig {
                step: 1e-2,
                ..BehaviourConfig::default()
            };
            let k = confirm(&Gains::PAPER, &search, &c, 0.02, &cfg).unwrap();
            assert!(k.confirmed, "{k:?}");
            assert!(k.below.stable && !k.above.stable);
            // near the equilibrium the measured rate is the linear one
            let rate = k.below.simulated.growth_rate.unwrap();
            let pred = k.below.simulated.predicted_rate;
            assert!((rate - pred).abs() < 0.05 * pred.abs(), "{rate} vs {pred}");
        }
    }

    #[test]
    fn no_crossing_is_reported_as_none_and_bad_ranges_are_refused() {
        let mut s = CriticalSearch::new(Parameter::Sigma, 0.6);
        s.hi = 0.2;
        let r = critical(&Gains::PAPER, &s).unwrap();
        assert!(r.stable_at_lo && r.crossings.is_empty() && r.critical.is_none());
        s.hi = 0.0;
        assert_eq!(
            critical(&Gains::PAPER, &s).unwrap_err().to_string(),
            "hi = 0 violates the rule lo < hi"
        );
        let mut s = CriticalSearch::new(Parameter::VRef, 0.5);
        s.lo = 0.0;
        assert_eq!(
            critical(&Gains::PAPER, &s).unwrap_err().to_string(),
            "lo = 0 violates the rule v_ref range inside v_ref > 0"
        );
    }

    #[test]
    fn eigenvalues_serialize_as_pairs() {
        let z = Eigenvalue(Complex::new(0.5, -2.0));
        assert_eq!(serde_json::to_string(&z).unwrap(), "[0.5,-2.0]");
    }
}
