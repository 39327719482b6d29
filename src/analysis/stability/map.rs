//! The stability map over a `(v_ref, σ)` grid.
//!
//! At every grid point the forward equilibrium, its largest real part and its kind
//! ([`Stability`]); per `v_ref` column every sign change of the largest real part along σ,
//! bisected to float resolution (the boundary curve: Hopf points where a complex pair
//! crosses); the paper's operating points I–V with their linear analysis and a confirming
//! simulation ([`simulate_near`]); and, with [`MapConfig::simulate`], the simulated behaviour at
//! every unstable grid point (limit cycle or spin-away). Columns are computed in parallel
//! (rayon keeps their order): the result is the same at any thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::behaviour::{simulate_near, BehaviourConfig, SimulatedBehaviour};
use super::critical::{bisect, crossing_at, max_real_part, CriticalSearch, Direction, Parameter};
use super::StabilityError;
use crate::analysis::equilibrium::{straight_line, Stability};
use crate::model::{Gains, InvalidValue};

/// Largest number of grid points of one map.
pub const MAX_POINTS: usize = 4_000_000;

/// A uniform axis `lo, …, hi` with `n ≥ 2` points (`n = 1`: just `lo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values.
    pub n: usize,
}

impl Axis {
    /// The `i`-th value (`lo + (hi − lo)·i/(n − 1)`, exactly `hi` at the end).
    pub fn value(&self, i: usize) -> f64 {
        if self.n <= 1 || i == 0 {
            self.lo
        } else if i + 1 == self.n {
            self.hi
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.n - 1) as f64
        }
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }

    fn validate(&self, name: &'static str) -> Result<(), InvalidValue> {
        for v in [self.lo, self.hi] {
            if !v.is_finite() {
                return Err(InvalidValue::not_finite(name, v));
            }
        }
        if self.n == 0 {
            return Err(InvalidValue::new(name, 0.0, "at least one grid point"));
        }
        if self.n > 1 && self.hi <= self.lo {
            return Err(InvalidValue::new(name, self.hi, "lo < hi"));
        }
        Ok(())
    }
}

/// Settings of [`stability_map`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapConfig {
    /// The `v_ref` axis (values `> 0`).
    pub v_ref: Axis,
    /// The σ axis.
    pub sigma: Axis,
    /// Simulate every unstable grid point ([`MapPoint::simulated`]).
    pub simulate: bool,
    /// Settings of every confirming simulation (operating points, and grid points with
    /// [`MapConfig::simulate`]).
    pub behaviour: BehaviourConfig,
}

impl Default for MapConfig {
    /// `v_ref ∈ [0.05, 1.2]`, σ ∈ [0, 1.2], 100 × 100, no grid simulations.
    fn default() -> Self {
        MapConfig {
            v_ref: Axis {
                lo: 0.05,
                hi: 1.2,
                n: 100,
            },
            sigma: Axis {
                lo: 0.0,
                hi: 1.2,
                n: 100,
            },
            simulate: false,
            behaviour: BehaviourConfig::default(),
        }
    }
}

impl MapConfig {
    /// Checks the rules: finite axes with `lo < hi` (unless one point), `v_ref > 0`, at most
    /// [`MAX_POINTS`] points, valid simulation settings.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        self.v_ref.validate("v_ref axis")?;
        self.sigma.validate("sigma axis")?;
        if self.v_ref.lo <= 0.0 {
            return Err(InvalidValue::new("v_ref axis", self.v_ref.lo, "v_ref > 0"));
        }
        let points = self.v_ref.n.saturating_mul(self.sigma.n);
        if points > MAX_POINTS {
            return Err(InvalidValue::new(
                "grid points",
                points as f64,
                "at most 4000000 grid points",
            ));
        }
        self.behaviour.validate()
    }
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapPoint {
    /// Reference speed.
    pub v_ref: f64,
    /// Slip.
    pub sigma: f64,
    /// The forward equilibrium.
    pub e: [f64; 3],
    /// Largest real part of its eigenvalues.
    pub max_re: f64,
    /// Its kind.
    pub kind: Stability,
    /// Locally exponentially stable.
    pub stable: bool,
    /// The simulated behaviour (unstable points with [`MapConfig::simulate`]).
    pub simulated: Option<SimulatedBehaviour>,
}

/// A point of the stability boundary: a sign change of the largest real part along σ at one
/// `v_ref` of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundaryPoint {
    /// The column's `v_ref`.
    pub v_ref: f64,
    /// The bisected σ.
    pub sigma: f64,
    /// A complex pair crosses (Hopf).
    pub hopf: bool,
    /// Which way, going up in σ.
    pub direction: Direction,
    /// `|Im λ|` of the crossing pair (Hopf).
    pub frequency: Option<f64>,
}

/// One of the paper's operating points, placed on the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatingPoint {
    /// `I`…`V`.
    pub name: String,
    /// Straight-line speed of its steady part.
    pub v_ref: f64,
    /// Its constant slip (I: 0, the limit of its decaying slip).
    pub sigma: f64,
    /// What it is.
    pub note: String,
    /// The forward equilibrium.
    pub e: [f64; 3],
    /// Largest real part.
    pub max_re: f64,
    /// Kind.
    pub kind: Stability,
    /// Stable.
    pub stable: bool,
    /// The stability boundary along σ at this `v_ref` (first loss of stability in [0, 5]).
    pub critical_sigma: Option<f64>,
    /// What the simulator does there.
    pub simulated: SimulatedBehaviour,
}

/// The map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityMap {
    /// Gains `[k1, k2, k3]`.
    pub gains: [f64; 3],
    /// The `v_ref` axis.
    pub v_ref: Axis,
    /// The σ axis.
    pub sigma: Axis,
    /// Grid points, `v_ref` slowest, σ fastest.
    pub points: Vec<MapPoint>,
    /// The boundary, by `v_ref` then σ.
    pub boundary: Vec<BoundaryPoint>,
    /// The paper's operating points I–V.
    pub operating_points: Vec<OperatingPoint>,
}

/// The paper's operating points `(name, v_ref, σ, note)`.
pub const PAPER_POINTS: [(&str, f64, f64, &str); 5] = [
    (
        "I",
        0.6,
        0.0,
        "reference (18), decaying sinc slip: sigma -> 0 on the final line",
    ),
    ("II", 0.6, 0.1, "reference (18), final line v_ref = 0.6"),
    ("III", 0.6, 0.5, "reference (18), final line v_ref = 0.6"),
    ("IV", 0.6, 1.0, "reference (18), final line v_ref = 0.6"),
    ("V", 0.3, 0.5, "straight line v_ref = 0.3"),
];

/// One independently computable part of a map: a `v_ref` column, or the operating points.
/// A map is its [`unit_count`] units, in index order ([`compute_unit`], [`assemble`]); a
/// sharded run computes a subset of them on each machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "unit", rename_all = "snake_case")]
pub enum MapUnit {
    /// Column `index` of the `v_ref` axis.
    Column {
        /// The column's index.
        index: usize,
        /// Its points, by increasing σ.
        points: Vec<MapPoint>,
        /// Its boundary points.
        boundary: Vec<BoundaryPoint>,
    },
    /// The paper's operating points (the last unit).
    OperatingPoints {
        /// I–V.
        points: Vec<OperatingPoint>,
    },
}

/// Why units do not make a map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AssembleError {
    /// A unit index is missing.
    #[error("unit {0} is missing")]
    Missing(usize),
    /// A unit index appears twice.
    #[error("unit {0} appears twice")]
    Duplicate(usize),
    /// A unit index past the end, or a unit of the wrong shape.
    #[error("unit {0} does not belong to this map")]
    Foreign(usize),
}

/// Number of units of the map of `cfg`: one per `v_ref` column, then the operating points.
pub fn unit_count(cfg: &MapConfig) -> usize {
    cfg.v_ref.n + 1
}

/// Computes unit `u` (`u < unit_count`) of the map of `cfg` (validated first).
pub fn compute_unit(gains: &Gains, cfg: &MapConfig, u: usize) -> Result<MapUnit, StabilityError> {
    cfg.validate()?;
    compute_unit_unchecked(gains, cfg, u)
}

fn compute_unit_unchecked(
    gains: &Gains,
    cfg: &MapConfig,
    u: usize,
) -> Result<MapUnit, StabilityError> {
    if u < cfg.v_ref.n {
        let (points, boundary) = column(gains, cfg, cfg.v_ref.value(u))?;
        Ok(MapUnit::Column {
            index: u,
            points,
            boundary,
        })
    } else if u == cfg.v_ref.n {
        let points = PAPER_POINTS
            .par_iter()
            .map(|&(name, v, s, note)| operating_point(gains, cfg, name, v, s, note))
            .collect::<Result<Vec<_>, StabilityError>>()?;
        Ok(MapUnit::OperatingPoints { points })
    } else {
        Err(InvalidValue::new("unit", u as f64, "unit < unit_count").into())
    }
}

/// The map from all its units (any order, each exactly once).
pub fn assemble(
    gains: &Gains,
    cfg: &MapConfig,
    units: Vec<MapUnit>,
) -> Result<StabilityMap, AssembleError> {
    let n = unit_count(cfg);
    let mut slots: Vec<Option<MapUnit>> = vec![None; n];
    for unit in units {
        let u = match &unit {
            MapUnit::Column { index, .. } if *index < cfg.v_ref.n => *index,
            MapUnit::Column { index, .. } => return Err(AssembleError::Foreign(*index)),
            MapUnit::OperatingPoints { .. } => cfg.v_ref.n,
        };
        if slots[u].is_some() {
            return Err(AssembleError::Duplicate(u));
        }
        slots[u] = Some(unit);
    }
    let mut points = Vec::with_capacity(cfg.v_ref.n * cfg.sigma.n);
    let mut boundary = Vec::new();
    let mut operating_points = Vec::new();
    for (u, slot) in slots.into_iter().enumerate() {
        match slot {
            None => return Err(AssembleError::Missing(u)),
            Some(MapUnit::Column {
                points: p,
                boundary: b,
                ..
            }) => {
                if p.len() != cfg.sigma.n {
                    return Err(AssembleError::Foreign(u));
                }
                points.extend(p);
                boundary.extend(b);
            }
            Some(MapUnit::OperatingPoints { points: o }) => operating_points = o,
        }
    }
    Ok(StabilityMap {
        gains: [gains.k1(), gains.k2(), gains.k3()],
        v_ref: cfg.v_ref,
        sigma: cfg.sigma,
        points,
        boundary,
        operating_points,
    })
}

/// The map of `cfg` (module docs): every unit in parallel, assembled. `progress` is called
/// once per finished unit.
pub fn stability_map(
    gains: &Gains,
    cfg: &MapConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<StabilityMap, StabilityError> {
    cfg.validate()?;
    let units = (0..unit_count(cfg))
        .into_par_iter()
        .map(|u| {
            let r = compute_unit_unchecked(gains, cfg, u);
            progress();
            r
        })
        .collect::<Result<Vec<_>, StabilityError>>()?;
    Ok(assemble(gains, cfg, units).expect("every unit computed once"))
}

type Column = (Vec<MapPoint>, Vec<BoundaryPoint>);

fn column(gains: &Gains, cfg: &MapConfig, v: f64) -> Result<Column, StabilityError> {
    let mut points = Vec::with_capacity(cfg.sigma.n);
    for j in 0..cfg.sigma.n {
        let s = cfg.sigma.value(j);
        let q = straight_line(gains, v, s)?;
        let simulated = if cfg.simulate && !q.stability.is_stable() {
            Some(simulate_near(gains, &q, &cfg.behaviour)?)
        } else {
            None
        };
        points.push(MapPoint {
            v_ref: v,
            sigma: s,
            e: [q.e[0], q.e[1], q.e[2]],
            max_re: q.max_real_part(),
            kind: q.stability,
            stable: q.stability.is_stable(),
            simulated,
        });
    }
    let search = CriticalSearch {
        parameter: Parameter::Sigma,
        fixed: v,
        lo: cfg.sigma.lo,
        hi: cfg.sigma.hi,
        scan: cfg.sigma.n.max(2) - 1,
    };
    let m = |s: f64| max_real_part(gains, v, s);
    let mut boundary = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if (a.max_re < 0.0) != (b.max_re < 0.0) {
            let (x, y) = bisect(&m, a.sigma, a.max_re, b.sigma)?;
            let direction = if a.max_re < 0.0 {
                Direction::LosesStability
            } else {
                Direction::GainsStability
            };
            let c = crossing_at(gains, &search, x.min(y), x.max(y), direction)?;
            boundary.push(BoundaryPoint {
                v_ref: v,
                sigma: c.value,
                hopf: c.hopf,
                direction,
                frequency: c.frequency,
            });
        }
    }
    Ok((points, boundary))
}

fn operating_point(
    gains: &Gains,
    cfg: &MapConfig,
    name: &'static str,
    v: f64,
    s: f64,
    note: &'static str,
) -> Result<OperatingPoint, StabilityError> {
    let q = straight_line(gains, v, s)?;
    let c = super::critical::critical(gains, &CriticalSearch::new(Parameter::Sigma, v))?;
    Ok(OperatingPoint {
        name: name.to_string(),
        v_ref: v,
        sigma: s,
        note: note.to_string(),
        e: [q.e[0], q.e[1], q.e[2]],
        max_re: q.max_real_part(),
        kind: q.stability,
        stable: q.stability.is_stable(),
        critical_sigma: c.critical.map(|c| c.value),
        simulated: simulate_near(gains, &q, &cfg.behaviour)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stability::Behaviour;

    fn small(simulate: bool) -> MapConfig {
        MapConfig {
            v_ref: Axis {
                lo: 0.2,
                hi: 0.8,
                n: 7,
            },
            sigma: Axis {
                lo: 0.0,
                hi: 1.0,
                n: 11,
            },
            simulate,
            behaviour: BehaviourConfig {
                t_end: 300.0,
                window: 60.0,
                step: 1e-2,
                ..BehaviourConfig::default()
            },
        }
    }

    #[test]
    fn the_map_agrees_with_the_pointwise_analysis_and_its_boundary() {
        let m = stability_map(&Gains::PAPER, &small(false), &|| {}).unwrap();
        assert_eq!(m.points.len(), 77);
        for p in &m.points {
            let q = straight_line(&Gains::PAPER, p.v_ref, p.sigma).unwrap();
            assert_eq!(p.max_re, q.max_real_part());
            assert!(p.simulated.is_none());
        }
        // one Hopf crossing per column (stable at σ = 0, unstable at σ = 1 for v ≥ 0.3)
        for b in &m.boundary {
            assert!(b.hopf && b.direction == Direction::LosesStability);
            let lo = max_real_part(&Gains::PAPER, b.v_ref, b.sigma * (1.0 - 1e-9)).unwrap();
            let hi = max_real_part(&Gains::PAPER, b.v_ref, b.sigma * (1.0 + 1e-9)).unwrap();
            assert!(lo < 0.0 && hi > 0.0, "v {} σ {}", b.v_ref, b.sigma);
        }
        // the boundary is where the grid's stability flips: exactly one per flipping column
        for i in 0..7 {
            let col = &m.points[i * 11..(i + 1) * 11];
            let flips = col
                .windows(2)
                .filter(|w| w[0].stable != w[1].stable)
                .count();
            let v = col[0].v_ref;
            assert_eq!(m.boundary.iter().filter(|b| b.v_ref == v).count(), flips);
        }
        let names: Vec<_> = m.operating_points.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["I", "II", "III", "IV", "V"]);
        let stable: Vec<_> = m.operating_points.iter().map(|o| o.stable).collect();
        assert_eq!(stable, [true, true, false, false, true]);
    }

    #[test]
    fn simulated_points_are_the_unstable_ones_and_thread_count_does_not_matter() {
        let cfg = small(true);
        let a = stability_map(&Gains::PAPER, &cfg, &|| {}).unwrap();
        for p in &a.points {
            assert_eq!(p.simulated.is_some(), !p.stable);
            if let Some(s) = &p.simulated {
                assert!(
                    !s.behaviour.settling(),
                    "{} {}: {:?}",
                    p.v_ref,
                    p.sigma,
                    s.behaviour
                );
            }
        }
        assert!(a.points.iter().any(|p| matches!(
            p.simulated.as_ref().map(|s| &s.behaviour),
            Some(Behaviour::SpinsAway { .. })
        )));
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = one.install(|| stability_map(&Gains::PAPER, &cfg, &|| {}).unwrap());
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
    }

    #[test]
    fn bad_axes_are_refused() {
        let mut cfg = small(false);
        cfg.v_ref.lo = 0.0;
        assert_eq!(
            stability_map(&Gains::PAPER, &cfg, &|| {})
                .unwrap_err()
                .to_string(),
            "v_ref axis = 0 violates the rule v_ref > 0"
        );
        let mut cfg = small(false);
        cfg.sigma.n = 0;
        assert!(stability_map(&Gains::PAPER, &cfg, &|| {}).is_err());
    }
}
