//! Polytopic models ("embeddings") of the nominal error dynamics `ė = f(θ, e)`
//! (docs/math.md §2).
//!
//! An embedding is a finite list of vertex matrices `A_j` together with the domain on which
//! `f(θ, e) ∈ conv{A_j e}` holds for every admissible `θ`. A quadratic Lyapunov inequality
//! checked at every vertex then holds for every `θ(t)` in the box and every `e` in the domain.
//!
//! * [`Embedding::E0`] — the linearization (15) at `e = 0`, affine in `θ`: its 8 vertices are
//!   the images of the 8 corners of Θ. Its conclusions are about the *linearized* system and
//!   hold for the robot only near `e = 0`: every E0 result is labelled `local`.
//!
//! * [`e1`] — exact quasi-LPV factorizations of the nonlinear `f` on a bounded domain of `e`;
//!   valid for every `e` in that domain (not only near 0).
//!
//! The vertex formulas are written once, generically over the number type
//! ([`Field`]), so that the SDP builder (f64) and the exact verifier (rationals) use the
//! same algebra.

pub mod e1;

use nalgebra::Matrix3;

use crate::model::{Gains, ParamBox};

pub use crate::model::Field;

/// Which polytopic model of `f` a certificate is built on (JSON: `"e0"`, `"e1"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Embedding {
    /// Linearization at `e = 0` (the paper's (15)); results are local.
    E0,
    /// The exact quasi-LPV factorization on a stated domain of `e` ([`e1`]); results hold
    /// for the nonlinear robot on that domain.
    E1,
}

impl Embedding {
    /// Parses `e0` / `e1`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "e0" => Some(Embedding::E0),
            "e1" => Some(Embedding::E1),
            _ => None,
        }
    }

    /// Name used on the command line and in JSON (`"e0"`).
    pub fn name(&self) -> &'static str {
        match self {
            Embedding::E0 => "e0",
            Embedding::E1 => "e1",
        }
    }

    /// The validity label results of this embedding carry ([`Validity::Local`] for E0,
    /// [`Validity::Nonlinear`] for E1).
    pub fn validity(&self) -> Validity {
        match self {
            Embedding::E0 => Validity::Local,
            Embedding::E1 => Validity::Nonlinear,
        }
    }
}

impl std::fmt::Display for Embedding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a result is about (JSON: `"local"`, `"nonlinear"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Validity {
    /// About the linearization at `e = 0` (E0): for the robot only near `e = 0`.
    Local,
    /// About the nonlinear robot on the model's domain (E1).
    Nonlinear,
}

impl Validity {
    /// `"local"` or `"nonlinear"`.
    pub fn name(&self) -> &'static str {
        match self {
            Validity::Local => "local",
            Validity::Nonlinear => "nonlinear",
        }
    }
}

impl std::fmt::Display for Validity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The polytopic model a certificate is built on: the embedding and, for E1, the box domain
/// `|e_i| ≤ d_i` and the factorization. [`VertexModel::build`] yields its vertices and the
/// record a certificate stores about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VertexModel {
    /// The linearization at `e = 0` (no domain).
    E0,
    /// The exact factorization on a box domain.
    E1 {
        /// Half-widths `d_i` of the box `|e_i| ≤ d_i`.
        domain: [f64; 3],
        /// How `f` is written as `Ã(θ, e) e`.
        factorization: e1::Factorization,
    },
}

/// The vertices of a [`VertexModel`] for a box Θ, and what a certificate records.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelVertices {
    /// The vertex matrices (E0: distinct corners of Θ; E1: corners of the intervals).
    pub vertices: Vec<Matrix3<f64>>,
    /// E1: the sound parameter intervals over the domain.
    pub intervals: Option<e1::E1Intervals>,
    /// E1: the record a certificate stores (factorization and the intervals it uses).
    pub record: Option<e1::E1Model>,
}

impl VertexModel {
    /// The embedding of this model.
    pub fn embedding(&self) -> Embedding {
        match self {
            VertexModel::E0 => Embedding::E0,
            VertexModel::E1 { .. } => Embedding::E1,
        }
    }

    /// The vertices for gains and box Θ.
    ///
    /// # Errors
    /// E1 only: the domain breaks a rule of [`e1::E1Domain`] (e.g. a heading extent ≥ π).
    pub fn build(&self, gains: &Gains, pbox: &ParamBox) -> Result<ModelVertices, e1::E1Error> {
        match *self {
            VertexModel::E0 => Ok(ModelVertices {
                vertices: e0_vertices(gains, pbox),
                intervals: None,
                record: None,
            }),
            VertexModel::E1 {
                domain,
                factorization,
            } => {
                let b = e1::E1Built::new(gains, pbox, domain, factorization)?;
                Ok(ModelVertices {
                    vertices: b.vertices,
                    intervals: Some(b.intervals),
                    record: Some(b.record),
                })
            }
        }
    }
}

/// The E0 vertex `A(θ) = [[−k1, ω, 0], [−k1 σ − ω, 0, v], [0, −k2 v, −k3]]` (row-major),
/// for any number type.
pub fn e0_vertex<T: Field>(k1: &T, k2: &T, k3: &T, v: &T, w: &T, s: &T) -> [[T; 3]; 3] {
    crate::model::linearization_generic(k1, k2, k3, v, w, s)
}

/// Corner values `(v, ω, σ)` of the box in the fixed order of [`ParamBox::corners`], generic
/// over the number type: `(μ, M_v)`, `(M_ω)`, `(M_σ)` are supplied by the caller.
pub fn box_corners<T: Field>(mu: &T, m_v: &T, m_omega: &T, m_sigma: &T) -> Vec<[T; 3]> {
    let mut out = Vec::with_capacity(8);
    for v in [mu.clone(), m_v.clone()] {
        for w in [-m_omega.clone(), m_omega.clone()] {
            for s in [-m_sigma.clone(), m_sigma.clone()] {
                out.push([v.clone(), w.clone(), s]);
            }
        }
    }
    out
}

/// The distinct E0 vertex matrices of a box, in the order of [`ParamBox::corners`] with
/// repeats dropped (a degenerate box such as `μ = M_v`, `M_ω = 0` has only 2 distinct
/// vertices; each repeat would only cost another LMI block).
pub fn e0_vertices(gains: &Gains, pbox: &ParamBox) -> Vec<Matrix3<f64>> {
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let all = box_corners(&pbox.mu(), &pbox.m_v(), &pbox.m_omega(), &pbox.m_sigma())
        .iter()
        .map(|[v, w, s]| {
            let a = e0_vertex(&k1, &k2, &k3, v, w, s);
            Matrix3::from_fn(|i, j| a[i][j])
        })
        .collect();
    distinct(all)
}

/// Keeps the first occurrence of each value, in order.
pub fn distinct<T: PartialEq>(items: Vec<T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::with_capacity(items.len());
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::linearization;

    #[test]
    fn e0_vertices_are_the_linearization_at_the_corners() {
        let g = Gains::new(1.0, 22.0, 0.8).unwrap();
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
        let vs = e0_vertices(&g, &b);
        assert_eq!(vs.len(), 8);
        for (a, th) in vs.iter().zip(b.corners()) {
            assert_eq!(*a, linearization(&g, &th));
        }
        // a straight-line box (μ = M_v, M_ω = 0) has two distinct vertices, σ = ∓M_σ
        let s = ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap();
        let vs = e0_vertices(&g, &s);
        assert_eq!(vs.len(), 2);
        assert_eq!(vs[0][(1, 0)], -g.k1() * -0.1);
    }

    /// A(θ) is affine in θ, so every interior θ gives a matrix in the vertices' convex hull
    /// with the trilinear weights of θ in the box.
    #[test]
    fn interior_parameters_are_convex_combinations_of_vertices() {
        let g = Gains::PAPER;
        let b = ParamBox::paper();
        let vs = e0_vertices(&g, &b);
        let th = crate::model::Theta {
            v_ref: 0.37,
            omega_ref: -0.21,
            sigma: 0.66,
        };
        let lam = |x: f64, lo: f64, hi: f64| (x - lo) / (hi - lo);
        let (lv, lw, ls) = (
            lam(th.v_ref, b.mu(), b.m_v()),
            lam(th.omega_ref, -b.m_omega(), b.m_omega()),
            lam(th.sigma, -b.m_sigma(), b.m_sigma()),
        );
        let mut hull = Matrix3::zeros();
        let mut k = 0;
        for wv in [1.0 - lv, lv] {
            for ww in [1.0 - lw, lw] {
                for ws in [1.0 - ls, ls] {
                    hull += vs[k] * (wv * ww * ws);
                    k += 1;
                }
            }
        }
        assert!((hull - linearization(&g, &th)).abs().max() < 1e-14);
    }
}
