//! The six-state closed loop: reference unicycle (3), robot with lateral slip (2), law (7).

use nalgebra::Vector3;

use super::reference::ReferenceProfile;
use super::slip::SlipProfile;
use crate::model::Gains;
use crate::ode::System;

/// What a slip closure may read: the time-`t` postures, the error (5) and the reference inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipState {
    /// Reference posture `(x_ref, y_ref, θ_ref)`.
    pub q_ref: [f64; 3],
    /// Robot posture `(x, y, θ)`.
    pub q_pos: [f64; 3],
    /// Error (5) in the robot frame, `e3` not wrapped.
    pub e: [f64; 3],
    /// Reference forward speed.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
}

/// Error (5): `e1 = cos θ Δx + sin θ Δy`, `e2 = −sin θ Δx + cos θ Δy`, `e3 = θ_ref − θ`
/// with `Δ = q_ref − q_pos` and `θ` the robot's heading. `e3` is not wrapped to (−π, π].
pub fn posture_error(q_ref: &[f64; 3], q_pos: &[f64; 3]) -> [f64; 3] {
    let (dx, dy) = (q_ref[0] - q_pos[0], q_ref[1] - q_pos[1]);
    let (s, c) = q_pos[2].sin_cos();
    [c * dx + s * dy, -s * dx + c * dy, q_ref[2] - q_pos[2]]
}

/// Everything the simulator computes at one instant besides the state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Signals {
    /// Error (5).
    pub e: [f64; 3],
    /// Reference inputs.
    pub v_ref: f64,
    /// Reference angular speed.
    pub omega_ref: f64,
    /// Slip.
    pub sigma: f64,
    /// Commanded forward speed (7).
    pub v_x: f64,
    /// Commanded angular speed (7).
    pub omega: f64,
}

/// The closed loop as an ODE system on `y = (x_ref, y_ref, θ_ref, x, y, θ)`. Evaluating the
/// right-hand side allocates nothing.
#[derive(Debug, Clone)]
pub struct RobotSystem<'a> {
    gains: Gains,
    reference: &'a ReferenceProfile,
    slip: &'a SlipProfile,
    /// Time inside the current integration segment that selects the profiles' pieces.
    piece_hint: f64,
}

impl<'a> RobotSystem<'a> {
    /// The closed loop for these gains and profiles.
    pub fn new(gains: Gains, reference: &'a ReferenceProfile, slip: &'a SlipProfile) -> Self {
        RobotSystem {
            gains,
            reference,
            slip,
            piece_hint: 0.0,
        }
    }

    /// Selects the pieces of piecewise profiles by the time `hint` (set to the midpoint of the
    /// segment being integrated).
    pub fn set_piece_hint(&mut self, hint: f64) {
        self.piece_hint = hint;
    }

    /// Inputs, error, slip and control at time `t` and state `y`.
    pub fn signals(&self, t: f64, y: &[f64; 6]) -> Signals {
        let q_ref = [y[0], y[1], y[2]];
        let q_pos = [y[3], y[4], y[5]];
        let e = posture_error(&q_ref, &q_pos);
        let (v_ref, omega_ref) = self.reference.eval_on_piece(t, self.piece_hint);
        let ctx = SlipState {
            q_ref,
            q_pos,
            e,
            v_ref,
            omega_ref,
        };
        let sigma = self.slip.eval_on_piece(t, self.piece_hint, &ctx);
        let (v_x, omega) = self
            .gains
            .control(v_ref, omega_ref, &Vector3::new(e[0], e[1], e[2]));
        Signals {
            e,
            v_ref,
            omega_ref,
            sigma,
            v_x,
            omega,
        }
    }
}

impl System<6> for RobotSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; 6], dy: &mut [f64; 6]) {
        let s = self.signals(t, y);
        let (sr, cr) = y[2].sin_cos();
        let (sp, cp) = y[5].sin_cos();
        dy[0] = s.v_ref * cr;
        dy[1] = s.v_ref * sr;
        dy[2] = s.omega_ref;
        dy[3] = s.v_x * (cp - s.sigma * sp);
        dy[4] = s.v_x * (sp + s.sigma * cp);
        dy[5] = s.omega;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{error_rhs, Theta};
    use std::f64::consts::PI;

    #[test]
    fn error_at_known_postures() {
        // Robot at the origin facing +x, reference one metre ahead: pure longitudinal error.
        assert_eq!(
            posture_error(&[1.0, 0.0, 0.0], &[0.0, 0.0, 0.0]),
            [1.0, 0.0, 0.0]
        );
        // Robot facing +y (θ = π/2), reference at +x: the reference is to its right (e2 < 0).
        let e = posture_error(&[1.0, 0.0, PI / 2.0], &[0.0, 0.0, PI / 2.0]);
        assert!(e[0].abs() < 1e-16 && (e[1] + 1.0).abs() < 1e-16 && e[2] == 0.0);
        // The paper's start: q_ref = 0, q_pos = (0.5, −0.75, −π/6).
        let e = posture_error(&[0.0; 3], &[0.5, -0.75, -PI / 6.0]);
        let (c, s) = ((PI / 6.0).cos(), (PI / 6.0).sin());
        // θ = −π/6: cos θ = c, sin θ = −s, Δ = (−0.5, 0.75).
        assert!((e[0] - (-0.5 * c - 0.75 * s)).abs() < 1e-15);
        assert!((e[1] - (-0.5 * s + 0.75 * c)).abs() < 1e-15);
        assert_eq!(e[2], PI / 6.0);
        // e3 is not wrapped.
        assert_eq!(posture_error(&[0.0, 0.0, 10.0], &[0.0, 0.0, -1.0])[2], 11.0);
    }

    #[test]
    fn six_state_model_reproduces_the_error_dynamics() {
        // d/dt e(q_ref, q_pos) along (2)+(3) must equal f + g of (8)–(10) (model::error_rhs).
        let reference = ReferenceProfile::Constant {
            v: 0.7,
            omega: -0.3,
        };
        let slip = SlipProfile::Constant(0.4);
        let gains = Gains::new(1.3, 7.0, 0.9).unwrap();
        let mut sys = RobotSystem::new(gains, &reference, &slip);
        let y = [0.3, -0.2, 0.9, 0.1, 0.25, 0.4];
        let mut dy = [0.0; 6];
        sys.rhs(0.0, &y, &mut dy);
        let h = 1e-6;
        let mut yp = y;
        let mut ym = y;
        for i in 0..6 {
            yp[i] += h * dy[i];
            ym[i] -= h * dy[i];
        }
        let ep = posture_error(&[yp[0], yp[1], yp[2]], &[yp[3], yp[4], yp[5]]);
        let em = posture_error(&[ym[0], ym[1], ym[2]], &[ym[3], ym[4], ym[5]]);
        let e = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
        let th = Theta {
            v_ref: 0.7,
            omega_ref: -0.3,
            sigma: 0.4,
        };
        let want = error_rhs(&gains, &th, &Vector3::new(e[0], e[1], e[2]));
        for i in 0..3 {
            let got = (ep[i] - em[i]) / (2.0 * h);
            assert!(
                (got - want[i]).abs() < 1e-8,
                "component {i}: {got} vs {}",
                want[i]
            );
        }
    }
}
