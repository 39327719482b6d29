//! The paper's simulations I–V (Table 1) and the validated simulation configuration.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use super::reference::ReferenceProfile;
use super::slip::{SincConvention, SlipProfile};
use super::{check_finite, check_rule, SimError};
use crate::model::{Gains, ParamBox};
use crate::ode::Options;

/// Length of the default steady-state window: the last 30 s, as the paper's `[770, 800]`.
pub const DEFAULT_WINDOW_LENGTH: f64 = 30.0;

/// Everything one simulation needs.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// Controller gains (7).
    pub gains: Gains,
    /// Reference inputs.
    pub reference: ReferenceProfile,
    /// Lateral slip.
    pub slip: SlipProfile,
    /// Robot initial posture `(x, y, θ)`.
    pub q0_pos: [f64; 3],
    /// Reference initial posture.
    pub q0_ref: [f64; 3],
    /// Final time (s), `> 0`; the simulation starts at 0.
    pub t_end: f64,
    /// Integrator options.
    pub options: Options,
    /// Steady-state window `[t0, t1]` with `0 ≤ t0 < t1 ≤ t_end`; `None`: the last 30 s
    /// (`[max(0, t_end − 30), t_end]`).
    pub window: Option<(f64, f64)>,
}

impl SimConfig {
    /// The window actually used (see [`SimConfig::window`]).
    pub fn resolved_window(&self) -> (f64, f64) {
        self.window
            .unwrap_or(((self.t_end - DEFAULT_WINDOW_LENGTH).max(0.0), self.t_end))
    }

    /// Checks every rule: finite postures, `t_end > 0`, window inside `[0, t_end]` and
    /// nonempty, valid profiles, tolerances positive.
    pub fn validate(&self) -> Result<(), SimError> {
        for (i, name) in ["x0", "y0", "theta0"].iter().enumerate() {
            check_finite(name, self.q0_pos[i])?;
        }
        for (i, name) in ["x_ref0", "y_ref0", "theta_ref0"].iter().enumerate() {
            check_finite(name, self.q0_ref[i])?;
        }
        check_rule("t_end", self.t_end, self.t_end > 0.0, "t_end > 0")?;
        let (w0, w1) = self.resolved_window();
        check_rule("window t0", w0, w0 >= 0.0, "0 <= t0 < t1 <= t_end")?;
        check_rule(
            "window t1",
            w1,
            w1 > w0 && w1 <= self.t_end,
            "0 <= t0 < t1 <= t_end",
        )?;
        check_rule(
            "rtol",
            self.options.rtol,
            self.options.rtol > 0.0,
            "rtol > 0",
        )?;
        check_rule(
            "atol",
            self.options.atol,
            self.options.atol > 0.0,
            "atol > 0",
        )?;
        self.reference.validate()?;
        self.slip.validate()?;
        Ok(())
    }

    /// The parameter box Θ that this simulation's `(v_ref, ω_ref, σ)` stay in over
    /// `[0, t_end]`: exact reference bounds, the slip bound of [`SlipProfile::abs_bound`].
    /// `None` when the slip has no known bound.
    pub fn param_box(&self) -> Result<Option<ParamBox>, SimError> {
        let (vmin, vmax, wmax) = self.reference.bounds(0.0, self.t_end);
        match self.slip.abs_bound(0.0, self.t_end) {
            Some(s) => Ok(Some(ParamBox::new(vmin, vmax, wmax, s)?)),
            None => Ok(None),
        }
    }
}

/// One of the paper's five simulations (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// Reference (18), `σ(t) = −2.8 e^{−0.03 t} sinc(t − 35)`.
    I,
    /// Reference (18), `σ = 0.1`.
    II,
    /// Reference (18), `σ = 0.5`.
    III,
    /// Reference (18), `σ = 1.0`.
    IV,
    /// Straight line `v_ref = 0.3`, `ω_ref = 0`, `σ = 0.5`.
    V,
}

/// The paper's Table 2 entry for a scenario (simulated error at or around t = 800 s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PaperRow {
    /// `e(800)` as printed.
    Final([f64; 3]),
    /// Oscillatory: the min and max of each component over `[770, 800]`.
    Envelope {
        /// Minimum of `e1, e2, e3`.
        min: [f64; 3],
        /// Maximum of `e1, e2, e3`.
        max: [f64; 3],
    },
    /// No row: the robot spins away (simulation IV).
    SpinsAway,
}

impl Scenario {
    /// All five, in order.
    pub const ALL: [Scenario; 5] = [
        Scenario::I,
        Scenario::II,
        Scenario::III,
        Scenario::IV,
        Scenario::V,
    ];

    /// The roman numeral.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::I => "I",
            Scenario::II => "II",
            Scenario::III => "III",
            Scenario::IV => "IV",
            Scenario::V => "V",
        }
    }

    /// The paper's setup: gains (1, 22, 0.8), `q_pos(0) = (0.5, −0.75, −π/6)`, `q_ref(0) = 0`,
    /// `t_end = 800`, `rtol = atol = 1e−12`, window `[770, 800]`. Scenario I uses the
    /// normalized sinc (see [`Scenario::config_with_sinc`]).
    pub fn config(self) -> SimConfig {
        self.config_with_sinc(SincConvention::Normalized)
    }

    /// As [`Scenario::config`], with the sinc convention of scenario I chosen (ignored by II–V).
    pub fn config_with_sinc(self, convention: SincConvention) -> SimConfig {
        let (reference, slip) = match self {
            Scenario::I => (
                ReferenceProfile::Paper18,
                SlipProfile::paper_sinc(convention),
            ),
            Scenario::II => (ReferenceProfile::Paper18, SlipProfile::Constant(0.1)),
            Scenario::III => (ReferenceProfile::Paper18, SlipProfile::Constant(0.5)),
            Scenario::IV => (ReferenceProfile::Paper18, SlipProfile::Constant(1.0)),
            Scenario::V => (
                ReferenceProfile::Constant { v: 0.3, omega: 0.0 },
                SlipProfile::Constant(0.5),
            ),
        };
        SimConfig {
            gains: Gains::PAPER,
            reference,
            slip,
            q0_pos: [0.5, -0.75, -PI / 6.0],
            q0_ref: [0.0; 3],
            t_end: 800.0,
            options: Options {
                rtol: 1e-12,
                atol: 1e-12,
                ..Options::default()
            },
            window: Some((770.0, 800.0)),
        }
    }

    /// The paper's Table 2 values (as printed, three significant digits; row V appears
    /// truncated rather than rounded: e1 = −0.031672… is printed −3.16e−2).
    pub fn paper_table2(self) -> PaperRow {
        match self {
            Scenario::I => PaperRow::Final([3.23e-23, -8.28e-13, 4.53e-13]),
            Scenario::II => PaperRow::Final([-2.98e-3, -6.04e-3, 9.97e-2]),
            Scenario::III => PaperRow::Envelope {
                min: [-8.84e-2, -1.00e-1, 6.30e-2],
                max: [1.04e-3, 6.13e-2, 8.30e-1],
            },
            Scenario::IV => PaperRow::SpinsAway,
            Scenario::V => PaperRow::Final([-3.16e-2, -5.62e-2, 4.63e-1]),
        }
    }

    /// The constant straight-line regime the scenario ends in, `(v_ref, σ)` with `ω_ref = 0`
    /// (for (18): `v_ref = 0.6` from t = 50 s on); `None` for I, whose slip decays to 0.
    pub fn steady_regime(self) -> Option<(f64, f64)> {
        match self {
            Scenario::I => None,
            Scenario::II => Some((0.6, 0.1)),
            Scenario::III => Some((0.6, 0.5)),
            Scenario::IV => Some((0.6, 1.0)),
            Scenario::V => Some((0.3, 0.5)),
        }
    }
}

impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scenario {
    type Err = SimError;
    /// Accepts `I`…`V` (any case) and `1`…`5`.
    fn from_str(s: &str) -> Result<Self, SimError> {
        match s.trim().to_ascii_uppercase().as_str() {
            "I" | "1" => Ok(Scenario::I),
            "II" | "2" => Ok(Scenario::II),
            "III" | "3" => Ok(Scenario::III),
            "IV" | "4" => Ok(Scenario::IV),
            "V" | "5" => Ok(Scenario::V),
            _ => Err(SimError::UnknownScenario(s.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_rejects_others() {
        assert_eq!("iii".parse::<Scenario>().unwrap(), Scenario::III);
        assert_eq!("5".parse::<Scenario>().unwrap(), Scenario::V);
        assert_eq!(
            "VI".parse::<Scenario>().unwrap_err().to_string(),
            "unknown scenario \"VI\": expected one of I, II, III, IV, V"
        );
    }

    #[test]
    fn validation_names_value_and_rule() {
        let mut c = Scenario::II.config();
        assert!(c.validate().is_ok());
        c.t_end = 0.0;
        c.window = None;
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "t_end = 0 violates the rule t_end > 0"
        );
        c.t_end = f64::NAN;
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "t_end = NaN is not a finite number"
        );
        let mut c = Scenario::II.config();
        c.window = Some((790.0, 810.0));
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "window t1 = 810 violates the rule 0 <= t0 < t1 <= t_end"
        );
        let mut c = Scenario::II.config();
        c.q0_pos[2] = f64::INFINITY;
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "theta0 = inf is not a finite number"
        );
        let mut c = Scenario::II.config();
        c.t_end = 10.0;
        c.window = None;
        assert_eq!(c.resolved_window(), (0.0, 10.0));
    }

    #[test]
    fn each_scenario_has_the_box_its_inputs_stay_in() {
        let b = Scenario::II.config().param_box().unwrap().unwrap();
        assert_eq!((b.mu(), b.m_omega(), b.m_sigma()), (0.1, 0.2 * PI, 0.1));
        assert!((b.m_v() - (0.1 + 0.3 * PI)).abs() < 1e-14);
        let b = Scenario::V.config().param_box().unwrap().unwrap();
        assert_eq!(
            (b.mu(), b.m_v(), b.m_omega(), b.m_sigma()),
            (0.3, 0.3, 0.0, 0.5)
        );
        let b = Scenario::I.config().param_box().unwrap().unwrap();
        // Peak of the normalized envelope at t = 35 − 1/π: 2.8 e^{−0.03 (35 − 1/π)}.
        assert!((b.m_sigma() - 2.8 * (-0.03 * (35.0 - 1.0 / PI)).exp()).abs() < 1e-14);
    }
}
