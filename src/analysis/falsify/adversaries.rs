//! The adversaries of a falsification run: the slip and the reference of each trial, as
//! simulator profiles, and the resonance the periodic ones aim at.

use nalgebra::Matrix3;

use crate::model::{linearization, Gains, ParamBox, Theta};
use std::sync::Arc;

use crate::certificate::Lyapunov;
use crate::sim::slip::worst_sigma;
use crate::sim::{FeedbackLaw, Quadratic, ReferenceProfile, SlipProfile, SlipState};

/// The quadratic whose growth a [`Adversary::WorstCase`] adversary maximizes (as a
/// [`Quadratic`] of the simulator: [`Target::quadratic`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The certificate's own `V = eᵀPe`.
    CertificateV,
    /// `‖e‖²`.
    Norm,
    /// The energy `½(k2 v e2 + k3 e3)² + ½ k2 v² e3²` of the lateral/heading oscillator of the
    /// straight-line linearization (`ė3` and `e3` of `ë3 + k3 ė3 + k2 v² e3 = −k2 v w`):
    /// maximizing its growth means `σ = M_σ sign(ė3)`, which drives the resonance.
    OscillatorEnergy,
}

impl Target {
    /// The simulator's quadratic for this target: the certificate's `p`, the identity, or the
    /// oscillator energy of the gains.
    pub fn quadratic(self, p: &Matrix3<f64>, gains: &Gains) -> Quadratic {
        match self {
            Target::CertificateV => Quadratic::Matrix(*p),
            Target::Norm => Quadratic::Norm,
            Target::OscillatorEnergy => Quadratic::OscillatorEnergy {
                k2: gains.k2(),
                k3: gains.k3(),
            },
        }
    }

    /// `cert-V`, `norm` or `energy`.
    pub fn name(self) -> &'static str {
        match self {
            Target::CertificateV => "cert-V",
            Target::Norm => "norm",
            Target::OscillatorEnergy => "energy",
        }
    }
}

/// How one trial chooses the slip `σ(t) ∈ [−M_σ, M_σ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Adversary {
    /// Zero-order-hold state feedback: on each hold interval σ is the bound whose sign
    /// maximizes `d/dt (eᵀQe)` at the interval's start ([`FeedbackLaw::WorstCase`]).
    WorstCase {
        /// Which quadratic.
        target: Target,
    },
    /// `σ(t) = M_σ sign(sin(freq·t + phase))` (`+M_σ` where the sine is 0).
    BangBang {
        /// Angular frequency (rad/s), `> 0`.
        freq: f64,
        /// Phase (rad).
        phase: f64,
    },
    /// Constant on `[k·dwell, (k+1)·dwell)`: with `u_k` the top 53 bits of
    /// `splitmix64(seed, k)` in `[0, 1)`, `M_σ (2u_k − 1)`, or with `extreme` `±M_σ` by
    /// `u_k ≥ ½`.
    RandomPiecewise {
        /// Seed of the pieces.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
        /// Only the values `±M_σ`.
        extreme: bool,
    },
    /// `σ(t) = sigma`.
    Constant {
        /// The value, `|sigma| ≤ M_σ`.
        sigma: f64,
    },
}

impl Adversary {
    /// The slip profile of this adversary for the bound `m_sigma`: the worst case as a
    /// [`SlipProfile::Feedback`] with hold period `dt_hold` (the quadratic of
    /// [`Target::CertificateV`] is `p`), bang-bang, random pieces ([`SlipProfile::RandomSign`]
    /// when `extreme`) or constant.
    pub fn slip(&self, m_sigma: f64, p: &Matrix3<f64>, gains: &Gains, dt_hold: f64) -> SlipProfile {
        match *self {
            Adversary::WorstCase { target } => SlipProfile::Feedback {
                hold: dt_hold,
                law: FeedbackLaw::WorstCase {
                    quadratic: target.quadratic(p, gains),
                    bound: m_sigma,
                },
            },
            Adversary::BangBang { freq, phase } => SlipProfile::BangBang {
                amplitude: m_sigma,
                omega: freq,
                phase,
            },
            Adversary::RandomPiecewise {
                seed,
                dwell,
                extreme: false,
            } => SlipProfile::RandomPiecewise {
                seed,
                amplitude: m_sigma,
                dwell,
            },
            Adversary::RandomPiecewise {
                seed,
                dwell,
                extreme: true,
            } => SlipProfile::RandomSign {
                seed,
                amplitude: m_sigma,
                dwell,
            },
            Adversary::Constant { sigma } => SlipProfile::Constant(sigma),
        }
    }

    /// [`Adversary::slip`] for a certificate whose `V` may be over a basis: the worst case for
    /// [`Target::CertificateV`] with a basis `V` is the zero-order-hold feedback
    /// `σ = ±M_σ` maximizing `∇V(e)·ė` (σ enters `ė2` only, through `−σ v_x`, so the sign is that
    /// of `−∂V/∂e2 · v_x`, [`crate::sim::slip::worst_sigma`]); everything else is
    /// [`Adversary::slip`] with the quadratic `p`.
    pub fn slip_for(
        &self,
        m_sigma: f64,
        v: &Lyapunov,
        p: &Matrix3<f64>,
        gains: &Gains,
        dt_hold: f64,
    ) -> SlipProfile {
        match (*self, v) {
            (
                Adversary::WorstCase {
                    target: Target::CertificateV,
                },
                Lyapunov::Basis { .. },
            ) => {
                let v = v.clone();
                SlipProfile::Feedback {
                    hold: dt_hold,
                    law: FeedbackLaw::Custom {
                        name: "worst-case(cert-V)".into(),
                        law: Arc::new(move |s: &SlipState| {
                            worst_sigma(v.gradient(&s.e)[1], s.v_x, m_sigma)
                        }),
                        bound: Some(m_sigma),
                    },
                }
            }
            _ => self.slip(m_sigma, p, gains, dt_hold),
        }
    }

    /// The kind, for grouping in reports: `worst-case(cert-V)`, `bang-bang`, `random`,
    /// `random-extreme`, `constant`, …
    pub fn kind(&self) -> String {
        match self {
            Adversary::WorstCase { target } => format!("worst-case({})", target.name()),
            Adversary::BangBang { .. } => "bang-bang".into(),
            Adversary::RandomPiecewise { extreme: false, .. } => "random".into(),
            Adversary::RandomPiecewise { extreme: true, .. } => "random-extreme".into(),
            Adversary::Constant { .. } => "constant".into(),
        }
    }

    /// A one-line description with the parameters.
    pub fn describe(&self) -> String {
        match self {
            Adversary::WorstCase { target } => format!(
                "worst case for {} (sigma at the bound maximizing its growth, zero-order hold)",
                target.name()
            ),
            Adversary::BangBang { freq, phase } => {
                format!("bang-bang sign(sin({freq:.5} t + {phase:.4}))")
            }
            Adversary::RandomPiecewise {
                seed,
                dwell,
                extreme,
            } => format!(
                "random piecewise {} dwell {dwell:.4} s seed {seed}",
                if *extreme { "+-M" } else { "uniform" }
            ),
            Adversary::Constant { sigma } => format!("constant sigma = {sigma}"),
        }
    }
}

/// The reference inputs of one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferencePlan {
    /// Constant `(v_ref, ω_ref)`.
    Constant {
        /// Forward speed.
        v_ref: f64,
        /// Angular speed.
        omega_ref: f64,
    },
    /// Constant on `[k·dwell, (k+1)·dwell)` with values drawn (seeded) from the box: each of
    /// `v_ref`, `ω_ref` at one of its bounds with probability ½, else uniform
    /// ([`ReferenceProfile::RandomPiecewise`]).
    RandomPiecewise {
        /// Seed.
        seed: u64,
        /// Piece length (s), `> 0`.
        dwell: f64,
    },
}

impl ReferencePlan {
    /// The simulator's reference profile of this plan in the box `b`.
    pub fn profile(&self, b: &ParamBox) -> ReferenceProfile {
        match *self {
            ReferencePlan::Constant { v_ref, omega_ref } => ReferenceProfile::Constant {
                v: v_ref,
                omega: omega_ref,
            },
            ReferencePlan::RandomPiecewise { seed, dwell } => ReferenceProfile::RandomPiecewise {
                seed,
                dwell,
                v: [b.mu(), b.m_v()],
                omega: [-b.m_omega(), b.m_omega()],
            },
        }
    }

    /// A one-line description.
    pub fn describe(&self) -> String {
        match self {
            ReferencePlan::Constant { v_ref, omega_ref } => {
                format!("const v_ref={v_ref} omega_ref={omega_ref}")
            }
            ReferencePlan::RandomPiecewise { seed, dwell } => {
                format!("random piecewise in the box, dwell {dwell:.3} s, seed {seed}")
            }
        }
    }
}

/// `|Im λ|` of the oscillatory eigenvalue pair of the linearization (15) at
/// `(v_ref, ω_ref, σ = 0)`; if all eigenvalues are real, the undamped lateral/heading
/// frequency `√k2 v_ref`.
pub fn resonance(gains: &Gains, v_ref: f64, omega_ref: f64) -> f64 {
    let a = linearization(
        gains,
        &Theta {
            v_ref,
            omega_ref,
            sigma: 0.0,
        },
    );
    let im = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.im.abs())
        .fold(0.0, f64::max);
    if im > 1e-9 {
        im
    } else {
        gains.k2().sqrt() * v_ref
    }
}

/// Lowest bang-bang frequency, relative to the linearization's `ω_res`. Below 0.8 because
/// large oscillations soften the loop (`sin e3 / e3 < 1`): on the straight box v_ref = 0.3,
/// M_σ = 0.5 the worst frequency is about 0.8·ω_res.
pub const FREQ_LO: f64 = 0.6;
/// Highest bang-bang frequency, relative to `ω_res`.
pub const FREQ_HI: f64 = 1.3;
