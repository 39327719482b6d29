//! # slipcert
//!
//! Computable robustness certificates for a differential-drive robot tracking a trajectory
//! while its wheels slip sideways, after Burghi, Iossaqui & Camino, *Stability analysis of
//! perturbed nonlinear systems applied to the tracking control of a wheeled mobile robot under
//! lateral slip*. The paper proves uniform ultimate boundedness qualitatively; this crate
//! computes the numbers, and checks them exactly.
//!
//! ## The system ([`model`])
//!
//! The posture error in the robot frame `e = (e1, e2, e3)` (eq. (5)) under the Fierro–Lewis
//! law `v_x = v_ref + k1 e1`, `ω = ω_ref + k2 v_ref e2 + k3 e3` obeys `ė = f(θ, e) + g(θ)`:
//!
//! ```text
//! f1 = −k1 e1 + e2 (ω_ref + k2 v_ref e2 + k3 e3) + v_ref (cos e3 − 1)
//! f2 = −e1 (ω_ref + k2 v_ref e2 + k3 e3 + k1 σ) + v_ref sin e3
//! f3 = −k2 v_ref e2 − k3 e3
//! g  = (0, −v_ref σ, 0),    ‖g‖ ≤ δ := M_v M_σ
//! ```
//!
//! with the scheduling parameters `θ = (v_ref, ω_ref, σ)` anywhere in the box
//! `Θ = [μ, M_v] × [−M_ω, M_ω] × [−M_σ, M_σ]`, varying arbitrarily fast.
//!
//! ## Polytopic models ([`embedding`])
//!
//! * **E0**: the linearization `A(θ) = ∂f/∂e(θ, 0)` (eq. (15)), affine in `θ`; its vertices are
//!   the images of the corners of Θ. Results on E0 are about the linearized system and are
//!   labelled `local`.
//! * **E1**: the exact factorization `f(θ, e) = Ã(θ, e) e` on a box domain `|e_i| ≤ d_i`, with
//!   the commanded turn rate `Ω`, `sin e3/e3` and `(cos e3 − 1)/e3` bounded soundly over the
//!   domain; `Ã ∈ conv{A_j}` for every `e` in the domain and every `θ ∈ Θ`. Results hold for the
//!   nonlinear robot on the domain and are labelled `nonlinear`.
//!
//! ## Certificates ([`certificate`])
//!
//! With `V = eᵀPe`, every vertex inequality below is an LMI solved by Clarabel ([`lmi`]).
//!
//! * **Lemma 1** (Khalil, Lemma 9.2): `c1 I ⪯ P ⪯ c2 I`, `A_jᵀP + PA_j ⪯ −c3 I`, `c4 = 2 c2`,
//!   `ρ = (c3/c4)·sqrt(c1/c2)`. If `δ < ρβd` (`0 < β < 1`, domain `‖e‖ < d`), then from
//!   `‖e(t0)‖ < sqrt(c1/c2)·d` the error decays at rate `γ = (1 − β)c3/(2c2)` until it is
//!   ultimately bounded by `u_b = δ/(ρβ)`. ρ is maximized over the condition number `κ` of `P`.
//! * **Invariant ellipsoid**: `[[A_jᵀP + PA_j + αP, PB], [BᵀP, −α/w̄²]] ⪯ 0` with `B = (0,1,0)ᵀ`,
//!   `w̄ = M_v M_σ`, gives `V̇ ≤ −α(V − 1)`: `E = {V ≤ 1}` is invariant and attracting, with the
//!   ultimate bounds `‖e‖ ≤ r` (`P ⪰ I/r²`) and `|e_i| ≤ sqrt((P⁻¹)_ii)`. On E1 the ellipsoid lies
//!   in the box its model holds on, and the largest level set `{V ≤ γ_b}` in the box is the
//!   certified basin.
//!
//! * **Shell certificates on the true dynamics** ([`certify_nonlinear`]): `V = z(e)ᵀPz(e)`
//!   for a basis `z` (quadratic `e`; lifted, quartic, sextic monomials; trig terms in
//!   `sin e3`, `1 − cos e3`), a rate `α > 0`, a basin level `γ_b > 1` and a box `R` with
//!   `V > γ_b` on `∂R`, such that
//!   `ψ(θ, e) = ∇V(e)·(f(θ, e) + g(θ)) + α (V(e) − 1) ≤ 0` on the shell
//!   `{1 ≤ V ≤ γ_b} ∩ R` for every `θ ∈ Θ` — proven by interval branch and bound on the
//!   nonlinear `f`, not on a polytope. Then `{V ≤ γ_b} ∩ R` is forward invariant and, while
//!   `V ≥ 1`, `V − 1 ≤ (V(t0) − 1) e^{−α (t − t0)}`: trajectories from the basin approach the
//!   ultimate set `{V ≤ 1} ∩ R` exponentially and stay once inside, and the sound bounds of
//!   that set (`‖e‖ ≤ r`, `|e_i| ≤ b_i`) are the certified ultimate bounds. The search is a
//!   homotopy: from the E1 ellipsoid (proven again as a shell certificate) it grows `M_σ` by
//!   steps whose SDP is posed on samples of the previous, proven shell inside a trust region;
//!   every accepted step is proven, the verifier's counterexamples join the samples, and a
//!   class that stalls hands its `V` to a richer basis. What it runs is a
//!   [`NonlinearPlan`] (presets for `certify`, `frontier` and `tune`).
//!
//! Export backs every constant off so that all inequalities hold strictly, and
//! [`certificate::verify`] re-derives every claim from the certificate's own inputs in exact
//! rational arithmetic ([`exact`]): the vertex matrices, the sound interval ends
//! of E1 (rational bounds for the transcendental functions, in the sound direction), each
//! matrix inequality by an exact LDLᵀ, each derived number by exact comparison. It never calls
//! the SDP solver or a floating-point eigen-solver. A certificate speaks about the f64 values it
//! stores (the box typed as `0.6` is the f64 nearest 0.6).
//!
//! Outcomes are values, not errors: [`certificate::Lemma1Outcome`] distinguishes a verified
//! certificate, a proof that none exists (Clarabel's Farkas ray, exported as a
//! `lemma1-infeasibility` certificate and checked exactly like every other claim), and an
//! inconclusive search (solver trouble, reduced-accuracy infeasibility, or a ray that fails
//! its check — never reported as infeasibility); `Err` is for invalid input.
//!
//! ## Simulation and analysis
//!
//! [`ode`] is an allocation-free DOP853 with dense output; [`sim`] integrates the six-state
//! robot and reference (eqs. (2), (3)) segment by segment between input breakpoints and
//! reproduces the paper's scenarios I–V; [`analysis`] holds the admissibility frontiers
//! (bisection on `M_σ`) and maps (the `(M_v, M_σ)` frontier of every certificate kind), the
//! straight-line equilibria of §8 with their stability boundary (Hopf points), the stability map
//! over `(v_ref, σ)`, and the falsifier that attacks a certificate with admissible adversarial
//! slip (or, with no certificate, the box itself: `analysis::falsify::box_attack`); `plot` (feature `plot`) draws SVG figures. The command line lives in the
//! binary (`src/main.rs`, feature `cli`): the library knows no clap, stdout or exit codes.
//!
//! The mathematics in full, with the notation the code uses, is `docs/math.md` in the
//! repository; the code cites it as `docs/math.md §N`.
//!
//! ## Using the library
//!
//! The entry points are re-exported here: [`certify`] (Lemma 1), [`certify_ellipsoid`] and
//! [`certify_nonlinear`] (shell certificates on the true dynamics) search a certificate,
//! [`verify`] re-checks one exactly, [`simulate`] runs a scenario, [`falsify`] attacks a
//! certificate with adversarial slip, [`largest_m_sigma`] / [`largest_m_sigma_ellipsoid`]
//! bisect the admissibility frontier and [`admissibility_map`] maps it over `M_v`, and
//! [`tune`] searches the gains for the best certified objective
//! (`examples/slippery_floor.rs` walks through most of them,
//! `examples/nonlinear_certificate.rs` through the nonlinear search). Outcome and error enums
//! are `#[non_exhaustive]`: match them with a wildcard arm.
//!
//! Certify the linearization (E0) on a small box with Lemma 1, then re-check the
//! certificate from its JSON:
//!
//! ```
//! use slipcert::{certify, verify, Certificate, Gains, Lemma1Config, Lemma1Outcome, ParamBox};
//!
//! let gains = Gains::PAPER;
//! // Θ = [μ, M_v] × [−M_ω, M_ω] × [−M_σ, M_σ]
//! let pbox = ParamBox::new(0.1, 0.6, 0.7, 0.1)?;
//! let cfg = Lemma1Config { record_time: false, ..Lemma1Config::default() };
//! let Lemma1Outcome::Certified(cert) = certify(&gains, &pbox, &cfg)? else {
//!     panic!("this box has a common quadratic Lyapunov function");
//! };
//! let g = cert.guarantee();
//! assert_eq!(g.method, "lemma1");
//! assert_eq!(g.validity, "local"); // E0 speaks about the linearization
//!
//! // what a reader of the file does: parse it and re-derive every claim exactly
//! let text = cert.to_json();
//! let report = verify(&Certificate::from_json(&text)?)?;
//! assert!(report.is_valid());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

// The BLAS/LAPACK symbols Clarabel's PSD cone calls come from this crate; naming it
// keeps the linker from dropping them.
use faer_lapack as _;

pub mod analysis;
pub mod certificate;
pub mod embedding;
pub mod exact;
pub mod interval;
pub mod lmi;
pub mod model;
pub mod ode;
#[cfg(feature = "plot")]
pub mod plot;
pub mod sim;

pub use analysis::falsify::{falsify, FalsifyConfig, FalsifyError, FalsifyReport, Verdict};
pub use analysis::frontier::{largest_m_sigma, largest_m_sigma_ellipsoid, Frontier};
pub use analysis::map::{admissibility_map, AdmissibilityMap, MapConfig};
pub use analysis::tune::{
    rule17, tune, Evaluation, GainRange, Rule17, TuneConfig, TuneError, TuneObjective, TuneResult,
};
pub use certificate::basis::Basis;
pub use certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
pub use certificate::format::{CertificateFile, FormatError, Objective};
pub use certificate::shell::{
    certify_nonlinear, BranchOutcome, BranchStatus, Event, NonlinearOutcome, NonlinearPlan,
    SearchError, SearchOptions, StageReport, StopReason, WalkReport, WalkStatus,
};
pub use certificate::verify::{verify, VerifyError};
pub use certificate::{
    certify, Certificate, CertificateError, Guarantee, Lemma1Config, Lemma1Domain, Lemma1Outcome,
    VerifyReport,
};
pub use embedding::Embedding;
pub use model::{Gains, ParamBox};
pub use sim::{
    simulate, ReferenceProfile, Sampling, Scenario, SimConfig, SimError, SimResult, SlipProfile,
};
