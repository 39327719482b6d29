//! The six-state closed loop: reference unicycle (3), robot with lateral slip (2), law (7).

use nalgebra::Vector3;

use super::reference::ReferenceProfile;
use super::slip::{SlipProfile, SlipState};
use crate::model::Gains;
use crate::ode::System;

/// Error (5): `e1 = cos θ Δx + sin θ Δy`, `e2 = −sin θ Δx + cos θ Δy`, `e3 = θ_ref − θ`
/// with `Δ = q_ref − q_pos` and `θ` the robot's heading. `e3` is not wrapped to (−π, π].
pub fn posture_error(q_ref: &[f64; 3], q_pos: &[f64; 3]) -> [f64; 3] {
    let (dx, dy) = (q_ref[0] - q_pos[0], q_ref[1] - q_pos[1]);
    let (s, c) = q_pos[2].sin_cos();
    [c * dx + s * dy, -s * dx + c * dy, q_ref[2] - q_pos[2]]
}

/// The postures `(q_ref, q_pos)` with the reference at the origin heading along +x that
/// realize the error `e` of (5): `θ = −e3`, `q_pos = −R(θ)ᵀ (e1, e2)` — the exact inverse of
/// [`posture_error`] (up to rounding). The closed loop is invariant under rigid motions of the
/// plane, so replacing the postures by these changes nothing but the size of the coordinates.
pub fn postures_for_error(e: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
    let theta = -e[2];
    let (s, c) = theta.sin_cos();
    let dx = c * e[0] - s * e[1];
    let dy = s * e[0] + c * e[1];
    ([0.0, 0.0, 0.0], [-dx, -dy, theta])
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
///
/// The simulator integrates segment by segment and calls [`RobotSystem::begin_segment`] at the
/// start of each: that selects the pieces of piecewise profiles and fixes the value of those
/// that are constant on the segment (including the σ a [`SlipProfile::Feedback`] law picks from
/// the state at the segment's start), so the right-hand side inside a segment is smooth.
#[derive(Debug, Clone)]
pub struct RobotSystem<'a> {
    gains: Gains,
    reference: &'a ReferenceProfile,
    slip: &'a SlipProfile,
    /// Time inside the current integration segment that selects the profiles' pieces.
    piece_hint: f64,
    /// The reference inputs on the current segment, when constant there.
    reference_on_piece: Option<(f64, f64)>,
    /// The slip on the current segment, when constant there.
    slip_on_piece: Option<f64>,
}

impl<'a> RobotSystem<'a> {
    /// The closed loop for these gains and profiles.
    pub fn new(gains: Gains, reference: &'a ReferenceProfile, slip: &'a SlipProfile) -> Self {
        RobotSystem {
            gains,
            reference,
            slip,
            piece_hint: 0.0,
            reference_on_piece: None,
            slip_on_piece: None,
        }
    }

    /// Selects the pieces of piecewise profiles by the time `hint` (set to the midpoint of the
    /// segment being integrated); piecewise-constant values are then looked up per evaluation
    /// (a [`SlipProfile::Feedback`] law is applied to the state of each evaluation — use
    /// [`RobotSystem::begin_segment`] for the zero-order hold).
    pub fn set_piece_hint(&mut self, hint: f64) {
        self.piece_hint = hint;
        self.reference_on_piece = None;
        self.slip_on_piece = None;
    }

    /// Starts the integration segment `[t0, t1]` from the state `y0`: selects the pieces by
    /// the segment's midpoint and fixes the values of the profiles that are constant on it
    /// (a feedback slip reads `y0` at `t0`: the hold instant).
    pub fn begin_segment(&mut self, t0: f64, t1: f64, y0: &[f64; 6]) {
        let e0 = posture_error(&[y0[0], y0[1], y0[2]], &[y0[3], y0[4], y0[5]]);
        self.begin_segment_with_error(t0, t1, y0, &e0);
    }

    /// [`RobotSystem::begin_segment`] with the error `e0 = posture_error(y0)` already known.
    pub(super) fn begin_segment_with_error(
        &mut self,
        t0: f64,
        t1: f64,
        y0: &[f64; 6],
        e0: &[f64; 3],
    ) {
        let hint = 0.5 * (t0 + t1);
        self.piece_hint = hint;
        self.reference_on_piece = self.reference.piece_value(hint);
        self.slip_on_piece = None;
        // Only a feedback law reads the state at the start of the piece.
        let state = if let SlipProfile::Feedback { .. } = self.slip {
            let (v_ref, omega_ref) = self.reference_at(t0);
            SlipState {
                q_ref: [y0[0], y0[1], y0[2]],
                q_pos: [y0[3], y0[4], y0[5]],
                e: *e0,
                v_ref,
                omega_ref,
                v_x: self
                    .gains
                    .control(v_ref, omega_ref, &Vector3::new(e0[0], e0[1], e0[2]))
                    .0,
            }
        } else {
            SlipState::default()
        };
        self.slip_on_piece = self.slip.piece_value(hint, &state);
    }

    #[inline(always)]
    fn reference_at(&self, t: f64) -> (f64, f64) {
        match self.reference_on_piece {
            Some(r) => r,
            None => self.reference.eval_on_piece(t, self.piece_hint),
        }
    }

    /// Inputs, error, slip and control at time `t` and state `y`.
    #[inline(always)]
    pub fn signals(&self, t: f64, y: &[f64; 6]) -> Signals {
        let q_ref = [y[0], y[1], y[2]];
        let q_pos = [y[3], y[4], y[5]];
        let e = posture_error(&q_ref, &q_pos);
        let (v_ref, omega_ref) = self.reference_at(t);
        let (v_x, omega) = self
            .gains
            .control(v_ref, omega_ref, &Vector3::new(e[0], e[1], e[2]));
        let sigma = match self.slip_on_piece {
            Some(s) => s,
            None => {
                let state = SlipState {
                    q_ref,
                    q_pos,
                    e,
                    v_ref,
                    omega_ref,
                    v_x,
                };
                self.slip.eval_on_piece(t, self.piece_hint, &state)
            }
        };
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
    // Inlined into the integrator's stage loop (measured: an out-of-line call per evaluation
    // costs ~5% of a falsification run).
    #[inline(always)]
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
