//! The paper's scenario boxes against the committed shell certificates (`docs/math.md §9`):
//! per simulation with slip (II–V), the best shell certificate whose box contains the
//! simulation's steady box (straight line, constant slip, `t ≥` [`super::STEADY_FROM`]), next to
//! the simulated steady state and the worst case an adversary finds against the certificate.
//!
//! The certificates are committed files embedded in the binary ([`EMBEDDED_SHELL_CERTIFICATES`],
//! the one table to update when new ones are committed). Their proofs are re-run here only on
//! request ([`super::PaperConfig::reprove_shell`]: the branch and bound of `slipcert verify`,
//! several seconds of CPU for the three quartic certificates); otherwise the report says they
//! are committed and proven by `slipcert verify`, which the test suite runs on every
//! committed file, and the unit test below checks that the embedded bytes are those files.
//! `slipcert paper` writes them next to the report so the user can run `verify` there.

use rayon::prelude::*;
use serde::Serialize;

use super::{BoxBounds, FalsifySettings, FalsifyVerdict, PaperError, PaperRun};
use crate::analysis::falsify::{falsify, FalsifyConfig, FalsifyReport};
use crate::certificate::basis::Basis;
use crate::certificate::format::CertificateFile;
use crate::certificate::verify::verify;
use crate::certificate::Certificate;
use crate::model::{Gains, ParamBox};
use crate::sim::Scenario;

/// A committed shell certificate embedded in the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmbeddedShell {
    /// File name under `certificates/` (and the name `slipcert paper` writes it under).
    pub file: &'static str,
    /// The committed JSON text, byte for byte.
    pub json: &'static str,
}

/// **The** table of committed shell certificates that `slipcert paper` reports. Each scenario
/// box gets the certificate with the smallest `‖e‖` bound among those whose box contains it;
/// a box with none is "none found", with the largest `M_σ` proven on its line. To report new
/// certificates, list their files here.
pub const EMBEDDED_SHELL_CERTIFICATES: &[EmbeddedShell] = &[
    EmbeddedShell {
        file: "shell-quartic-straight-v0.6-msigma0.1.json",
        json: include_str!("../../../certificates/shell-quartic-straight-v0.6-msigma0.1.json"),
    },
    EmbeddedShell {
        file: "shell-quartic-straight-v0.3-msigma0.5.json",
        json: include_str!("../../../certificates/shell-quartic-straight-v0.3-msigma0.5.json"),
    },
    EmbeddedShell {
        file: "shell-quartic-straight-v0.6-msigma0.2.json",
        json: include_str!("../../../certificates/shell-quartic-straight-v0.6-msigma0.2.json"),
    },
];

/// Falsification settings of the shell rows: more trials than the ellipsoid rows (these are
/// the certificates the report stands behind for the real robot). Thirty trials run every
/// combination of the ten adversary kinds and the three kinds of start once (trial `i` uses
/// kind `i mod 10` and start `i mod 3`: [`trials`](crate::analysis::falsify::trials())).
pub fn shell_falsify_config() -> FalsifyConfig {
    FalsifyConfig {
        trials: 30,
        t_end: 100.0,
        late_window: 40.0,
        ..FalsifyConfig::default()
    }
}

/// How the proof of an embedded certificate stands in this report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ProofCheck {
    /// Re-proven here by the full `verify` (branch and bound on the true dynamics).
    Reproved {
        /// Whether every check passed.
        valid: bool,
    },
    /// Not re-run here: committed, proven by `slipcert verify` (the test suite re-verifies
    /// every committed file; the file is written next to the report).
    Committed,
}

/// The adversary against a shell certificate on a scenario box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellFalsification {
    /// Trials.
    pub trials: usize,
    /// Length of each trial (s).
    pub t_end: f64,
    /// Largest late `‖e‖` found.
    pub found_norm: Option<f64>,
    /// Largest late `|e_i|` found.
    pub found_components: Option<[f64; 3]>,
    /// Certified / found for `‖e‖`.
    pub norm_ratio: Option<f64>,
    /// The conclusion.
    pub verdict: FalsifyVerdict,
}

/// The shell certificate result of one scenario box.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ShellScenarioResult {
    /// A committed certificate whose box contains the scenario's steady box.
    Certified {
        /// Its file ([`EmbeddedShell::file`]).
        file: String,
        /// Its basis.
        basis: Basis,
        /// Its box's `M_σ` (at least the scenario's).
        m_sigma: f64,
        /// Decay rate `α`.
        alpha: f64,
        /// Basin level `γ_b`.
        gamma_b: f64,
        /// Ultimate bound of `‖e‖` (on `{V ≤ 1} ∩ R`).
        radius: f64,
        /// Ultimate bounds of `|e_i|`.
        component_bounds: [f64; 3],
        /// Whether the simulated steady state (window extremes) lies within the component
        /// bounds (`None`: no window).
        contains_simulated: Option<bool>,
        /// How its proof stands here.
        proof: ProofCheck,
        /// The adversary against it.
        falsification: ShellFalsification,
    },
    /// No committed certificate covers the box: none found (not a proof that none exists).
    NoneFound {
        /// The `M_σ` the box needs.
        needed_m_sigma: f64,
        /// The largest `M_σ` a committed certificate proves on this straight line.
        line_frontier: Option<f64>,
        /// Its file.
        frontier_file: Option<String>,
    },
    /// The simulation diverges (the robot spins away): nothing is certified for it.
    NeverCertified {
        /// The simulator's divergence message.
        diverged: String,
    },
}

/// One scenario box with slip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellScenarioRow {
    /// `II`…`V`.
    pub simulation: &'static str,
    /// The steady box (straight line, `|σ|`).
    pub bounds: BoxBounds,
    /// Simulated largest `‖e‖` over the steady window (`None`: diverged).
    pub simulated_max_norm: Option<f64>,
    /// Simulated largest `|e_i|` over the window.
    pub simulated_max_abs: Option<[f64; 3]>,
    /// The certificate.
    pub result: ShellScenarioResult,
}

/// The shell section of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellCertificateReport {
    /// The embedded files, in table order.
    pub files: Vec<String>,
    /// Whether their proofs were re-run here.
    pub reproved: bool,
    /// Falsification settings of the rows.
    pub falsify_settings: FalsifySettings,
    /// One row per simulation with slip.
    pub rows: Vec<ShellScenarioRow>,
}

/// An embedded certificate, parsed.
struct Embedded {
    file: &'static str,
    cert: Certificate,
    proof: ProofCheck,
}

fn parse(e: &EmbeddedShell, reprove: bool) -> Result<Embedded, PaperError> {
    let bad = |reason: String| PaperError::Embedded {
        file: e.file,
        reason,
    };
    let mut f = CertificateFile::from_json(e.json).map_err(|x| bad(x.to_string()))?;
    if f.certificates.len() != 1 || f.certificates[0].shell_claims().is_none() {
        return Err(bad("not one shell certificate".into()));
    }
    let cert = f.certificates.remove(0);
    let proof = if reprove {
        let v = verify(&cert).map_err(|x| bad(x.to_string()))?;
        ProofCheck::Reproved {
            valid: v.is_valid(),
        }
    } else {
        ProofCheck::Committed
    };
    Ok(Embedded {
        file: e.file,
        cert,
        proof,
    })
}

/// Whether `c` speaks about the controller `gains` on a box containing `b`.
fn contains(c: &Certificate, gains: &Gains, b: &ParamBox) -> bool {
    let (g, p) = (&c.gains, &c.param_box);
    g.k1 == gains.k1()
        && g.k2 == gains.k2()
        && g.k3 == gains.k3()
        && p.mu <= b.mu()
        && b.m_v() <= p.m_v
        && b.m_omega() <= p.m_omega
        && b.m_sigma() <= p.m_sigma
}

fn radius(e: &Embedded) -> f64 {
    e.cert.shell_claims().map_or(f64::INFINITY, |s| s.radius)
}

/// A scenario box with slip as the shell rows need it.
struct Case {
    simulation: &'static str,
    v_ref: f64,
    sigma: f64,
    /// The simulator's divergence message, if it diverged.
    diverged: Option<String>,
    /// `(max ‖e‖, max |e_i|)` over the steady window.
    window: Option<(f64, [f64; 3])>,
}

fn case(run: &PaperRun) -> Option<Case> {
    let (v_ref, sigma) = run.scenario.steady_regime()?;
    let r = &run.result;
    Some(Case {
        simulation: run.scenario.name(),
        v_ref,
        sigma,
        diverged: r.diverged.as_ref().map(ToString::to_string),
        window: r.window.filter(|_| r.diverged.is_none()).map(|w| {
            (
                w.max_norm,
                std::array::from_fn(|i| w.min[i].abs().max(w.max[i].abs())),
            )
        }),
    })
}

/// The certificate [`row_for`] reports for a steady box: the one with the smallest `‖e‖` bound
/// among those whose box contains it (an index into `embedded`).
fn best_for(gains: &Gains, steady: &ParamBox, embedded: &[Embedded]) -> Option<usize> {
    embedded
        .iter()
        .enumerate()
        .filter(|(_, e)| contains(&e.cert, gains, steady))
        .min_by(|a, b| radius(a.1).total_cmp(&radius(b.1)))
        .map(|(i, _)| i)
}

/// The steady box of a case: its straight line, `|σ|`.
fn steady_box(v_ref: f64, sigma: f64) -> Result<ParamBox, PaperError> {
    Ok(ParamBox::new(v_ref, v_ref, 0.0, sigma.abs())?)
}

/// The falsification of every embedded certificate that is the best for one of the steady
/// regimes `(v_ref, σ)` (`None` for the others), in parallel. The falsification of a
/// certificate depends only on the certificate, the gains and `fc`, not on the simulation, so
/// it runs alongside the simulations; a certificate picked by several boxes is attacked once.
/// (A row whose simulation diverged does not show it.)
fn falsify_picked(
    gains: &Gains,
    regimes: &[(f64, f64)],
    embedded: &[Embedded],
    fc: &FalsifyConfig,
) -> Result<Vec<Option<FalsifyReport>>, PaperError> {
    let mut picked = vec![false; embedded.len()];
    for &(v_ref, sigma) in regimes {
        if let Some(i) = best_for(gains, &steady_box(v_ref, sigma)?, embedded) {
            picked[i] = true;
        }
    }
    embedded
        .par_iter()
        .zip(&picked)
        .map(|(e, &p)| {
            p.then(|| falsify(gains, &e.cert.guarantee(), fc, &|| {}))
                .transpose()
                .map_err(PaperError::from)
        })
        .collect()
}

/// The row of case `c`; `falsified[i]` is the falsification of `embedded[i]` by
/// [`falsify_picked`] (present for the certificate this case picks).
fn row_for(
    gains: &Gains,
    c: &Case,
    embedded: &[Embedded],
    falsified: &[Option<FalsifyReport>],
    fc: &FalsifyConfig,
) -> Result<ShellScenarioRow, PaperError> {
    let steady = steady_box(c.v_ref, c.sigma)?;
    let best = best_for(gains, &steady, embedded);
    let max_abs = c.window.map(|w| w.1);
    let result = match (&c.diverged, best) {
        (Some(d), _) => ShellScenarioResult::NeverCertified {
            diverged: d.clone(),
        },
        (None, Some(i)) => {
            let e = &embedded[i];
            let s = e
                .cert
                .shell_claims()
                .expect("parsed as a shell certificate");
            let rep = falsified[i]
                .as_ref()
                .expect("the picked certificate was falsified");
            ShellScenarioResult::Certified {
                file: e.file.to_string(),
                basis: s.basis,
                m_sigma: e.cert.param_box.m_sigma,
                alpha: s.alpha,
                gamma_b: s.gamma_b,
                radius: s.radius,
                component_bounds: s.component_bounds,
                contains_simulated: max_abs.map(|a| (0..3).all(|i| a[i] <= s.component_bounds[i])),
                proof: e.proof,
                falsification: ShellFalsification {
                    trials: fc.trials,
                    t_end: fc.t_end,
                    found_norm: rep.found_norm.map(|f| f.value),
                    found_components: rep.found_components.map(|c| c.map(|f| f.value)),
                    norm_ratio: rep.norm_ratio,
                    verdict: rep.verdict.into(),
                },
            }
        }
        (None, None) => {
            // the largest M_σ proven on this line by a committed certificate
            let line = ParamBox::new(c.v_ref, c.v_ref, 0.0, 0.0)?;
            let on_line = embedded
                .iter()
                .filter(|e| contains(&e.cert, gains, &line))
                .max_by(|a, b| {
                    a.cert
                        .param_box
                        .m_sigma
                        .total_cmp(&b.cert.param_box.m_sigma)
                });
            ShellScenarioResult::NoneFound {
                needed_m_sigma: c.sigma.abs(),
                line_frontier: on_line.map(|e| e.cert.param_box.m_sigma),
                frontier_file: on_line.map(|e| e.file.to_string()),
            }
        }
    };
    Ok(ShellScenarioRow {
        simulation: c.simulation,
        bounds: (&steady).into(),
        simulated_max_norm: c.window.map(|w| w.0),
        simulated_max_abs: max_abs,
        result,
    })
}

/// What the shell section computes before the simulations are known: the embedded
/// certificates (re-proven if asked) and the falsification of those the scenario boxes pick.
pub(super) struct ShellPlan {
    embedded: Vec<Embedded>,
    falsified: Vec<Option<FalsifyReport>>,
}

/// The [`ShellPlan`] for the scenarios with a steady regime among `scenarios`.
pub(super) fn shell_plan(
    gains: &Gains,
    scenarios: &[Scenario],
    reprove: bool,
) -> Result<ShellPlan, PaperError> {
    let embedded = EMBEDDED_SHELL_CERTIFICATES
        .par_iter()
        .map(|e| parse(e, reprove))
        .collect::<Result<Vec<_>, _>>()?;
    let regimes: Vec<(f64, f64)> = scenarios.iter().filter_map(|s| s.steady_regime()).collect();
    let falsified = falsify_picked(gains, &regimes, &embedded, &shell_falsify_config())?;
    Ok(ShellPlan {
        embedded,
        falsified,
    })
}

/// The shell section of the report, and the embedded files as `(file, committed text)` for
/// the caller to write.
pub(super) fn shell_report(
    gains: &Gains,
    plan: &ShellPlan,
    runs: &[PaperRun],
    reprove: bool,
) -> Result<(ShellCertificateReport, Vec<(String, String)>), PaperError> {
    let embedded = &plan.embedded;
    let fc = shell_falsify_config();
    let rows = runs
        .iter()
        .filter_map(case)
        .map(|c| row_for(gains, &c, embedded, &plan.falsified, &fc))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((
        ShellCertificateReport {
            files: embedded.iter().map(|e| e.file.to_string()).collect(),
            reproved: reprove,
            falsify_settings: FalsifySettings {
                trials: fc.trials,
                t_end: fc.t_end,
                late_window: fc.late_window,
                seed: fc.seed,
            },
            rows,
        },
        EMBEDDED_SHELL_CERTIFICATES
            .iter()
            .map(|e| (e.file.to_string(), e.json.to_string()))
            .collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every embedded certificate parses as one shell certificate, re-proves, is the committed
    /// file byte for byte, and none claims the box of simulation IV (straight 0.6 m/s,
    /// |σ| ≤ 1), where the robot spins away.
    #[test]
    fn embedded_certificates_verify_are_the_committed_files_and_none_claims_iv() {
        let iv = ParamBox::new(0.6, 0.6, 0.0, 1.0).unwrap();
        assert!(!EMBEDDED_SHELL_CERTIFICATES.is_empty());
        for e in EMBEDDED_SHELL_CERTIFICATES {
            let p = parse(e, true).unwrap();
            assert_eq!(p.proof, ProofCheck::Reproved { valid: true }, "{}", e.file);
            assert!(
                !contains(&p.cert, &Gains::PAPER, &iv),
                "{} claims IV",
                e.file
            );
            let on_disk = std::fs::read_to_string(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("certificates")
                    .join(e.file),
            )
            .unwrap();
            assert_eq!(on_disk, e.json, "{}", e.file);
        }
    }

    /// The three outcomes on the committed 0.6 m/s certificate of the largest M_σ: a box it covers
    /// is certified, falsified and held, with the simulated amplitude compared with its
    /// bounds; a box with more slip is none found with that certificate as the line's
    /// frontier; a diverged run is never certified even where a certificate would cover it.
    #[test]
    fn rows_certify_covered_boxes_report_the_frontier_and_never_a_diverged_run() {
        let embedded: Vec<Embedded> = EMBEDDED_SHELL_CERTIFICATES
            .iter()
            .map(|e| parse(e, false).unwrap())
            .collect();
        // the 0.6 m/s line's certificate of the largest M_σ: the only one covering its M_σ
        let e = embedded
            .iter()
            .filter(|e| e.cert.param_box.mu == 0.6 && e.cert.param_box.m_omega == 0.0)
            .max_by(|a, b| {
                a.cert
                    .param_box
                    .m_sigma
                    .total_cmp(&b.cert.param_box.m_sigma)
            })
            .expect("a certificate on the 0.6 m/s line");
        let m = e.cert.param_box.m_sigma;
        let fc = FalsifyConfig {
            trials: 20,
            t_end: 40.0,
            late_window: 10.0,
            ..FalsifyConfig::default()
        };
        // the falsification of every certificate picked by the boxes of the cases below
        let falsified =
            falsify_picked(&Gains::PAPER, &[(0.6, m), (0.6, 2.0 * m)], &embedded, &fc).unwrap();
        assert_eq!(falsified.iter().filter(|f| f.is_some()).count(), 1);
        let mk = |sigma: f64, diverged: Option<String>, amp: f64| Case {
            simulation: "test",
            v_ref: 0.6,
            sigma,
            diverged,
            window: Some((amp, [0.0, 0.0, amp])),
        };
        let r = row_for(
            &Gains::PAPER,
            &mk(m, None, 0.05),
            &embedded,
            &falsified,
            &fc,
        )
        .unwrap();
        let ShellScenarioResult::Certified {
            file,
            radius,
            contains_simulated,
            falsification: f,
            proof,
            ..
        } = &r.result
        else {
            panic!("{r:?}")
        };
        assert_eq!(file, e.file);
        assert_eq!(*proof, ProofCheck::Committed);
        assert_eq!(*contains_simulated, Some(true));
        assert_eq!(f.verdict, FalsifyVerdict::Held);
        let found = f.found_norm.unwrap();
        assert!(found > 0.0 && found <= *radius, "{found} vs {radius}");
        // an amplitude beyond the e3 bound is reported as outside
        let r = row_for(
            &Gains::PAPER,
            &mk(m, None, 10.0),
            &embedded,
            &falsified,
            &fc,
        )
        .unwrap();
        assert!(matches!(
            r.result,
            ShellScenarioResult::Certified {
                contains_simulated: Some(false),
                ..
            }
        ));
        let r = row_for(
            &Gains::PAPER,
            &mk(2.0 * m, None, 0.1),
            &embedded,
            &falsified,
            &fc,
        )
        .unwrap();
        assert_eq!(
            r.result,
            ShellScenarioResult::NoneFound {
                needed_m_sigma: 2.0 * m,
                line_frontier: Some(m),
                frontier_file: Some(e.file.to_string()),
            }
        );
        let r = row_for(
            &Gains::PAPER,
            &mk(m, Some("spun".into()), 0.1),
            &embedded,
            &falsified,
            &fc,
        )
        .unwrap();
        assert_eq!(
            r.result,
            ShellScenarioResult::NeverCertified {
                diverged: "spun".into()
            }
        );
    }

    #[test]
    fn containment_is_of_the_whole_box_and_the_gains() {
        let f = CertificateFile::from_json(EMBEDDED_SHELL_CERTIFICATES[0].json).unwrap();
        let c = &f.certificates[0];
        let b = &c.param_box;
        let inside = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma).unwrap();
        assert!(contains(c, &Gains::PAPER, &inside));
        let more_slip = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma * 1.01).unwrap();
        assert!(!contains(c, &Gains::PAPER, &more_slip));
        let faster = ParamBox::new(b.mu, b.m_v * 1.01, b.m_omega, b.m_sigma).unwrap();
        assert!(!contains(c, &Gains::PAPER, &faster));
        let other = Gains::new(1.0, 20.0, 0.8).unwrap();
        assert!(!contains(c, &other, &inside));
    }
}
