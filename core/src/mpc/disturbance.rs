//! Offset-free MPC: the constant part of what the single-rigid-body model misses, estimated from
//! the model's own one-step prediction errors and fed back into its dynamics.
//!
//! The MPC's model knows the robot's nominal mass, inertia and COM and nothing else. A payload,
//! a heavier or lighter trunk, weaker motors, or a WBC that cannot quite deliver the planned forces
//! all show up the same way: the state one MPC step after a solve is not the state the solve
//! predicted. Without feedback of that error the MPC settles where its correction balances the
//! unmodelled load, a steady offset (measured: a 3 kg payload 5 cm ahead of the A1's COM, 25 % of
//! its mass, sagged its trunk by 3 cm and pitched it by 0.1 rad within 0.8 s of walking, with
//! the four vertical forces still equal to within 1 N, and it fell in 3 of 4 runs).
//!
//! The estimate `a` (linear, then angular acceleration; world axes) is added to the model's
//! dynamics as gravity is (qp.rs). If the truth holds a constant a*, the error of the velocity
//! predicted one step of dt ahead is e = (a* − a) dt, and the update a ← a + e / τ gives
//! a_{n+1} − a* = (1 − dt / τ)(a_n − a*): a first-order filter of time constant τ.
//!
//! τ is the MPC's horizon, 0.7 s: the MPC holds the estimate constant over its horizon, so an
//! estimate that followed faster changes would be extrapolated where they no longer hold, and one
//! much slower would leave a sag in place for several horizons. It also averages the model's
//! stride-periodic errors (the swing legs' reactions, the touch-down impacts): the filter passes
//! 1 / sqrt(1 + (2π f τ)²) of a component at f, 0.11 at a 2 Hz stride.
//!
//! Only what a load carried by the trunk does is estimated: its weight (the vertical force) and the
//! moment of its weight about the COM (about the two horizontal axes). The horizontal forces and the
//! torque about the vertical are held at zero: on a legged robot they come from pushes, which are
//! impulses that the footholds must catch, not constant loads, and an estimate of them winds up
//! with every push and then holds the MPC against a push that has passed (measured with all six
//! components estimated, over the robustness scorecard's 144 push bisections: the smallest felling
//! impulse went down in 37 directions and up in 32). A slope's share of gravity along it is the
//! other horizontal load; the ground plane and the velocity feedback carry it.
//!
//! The estimated components are bounded by what the contacts could oppose, so that an estimate
//! taken during a fall or a slip (when the model's premise, feet that hold, is false) cannot grow
//! without bound: vertically g (a load as heavy again as the robot), and about each horizontal
//! axis the angular acceleration of the weight acting at the nominal feet's lever arm,
//! m g ℓ / I_axis.

use super::state::MpcState;
use crate::snapshot::snapshot_fields;

/// Componentwise bounds of the estimate (m/s², rad/s²): a component bounded by 0 is not estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceBounds {
    pub linear: [f64; 3],
    pub angular: [f64; 3],
}

impl DisturbanceBounds {
    /// The bounds of the module doc for a body of `mass` (kg) and principal inertias
    /// `inertia_diagonal` (kg m², body axes; the trunk is near level when walking, so they stand
    /// for the world axes) on feet whose mean horizontal distance from the COM is `lever_arm` (m),
    /// under gravity of magnitude `gravity`.
    pub fn from_body(mass: f64, inertia_diagonal: [f64; 3], lever_arm: f64, gravity: f64) -> Self {
        let moment = mass * gravity * lever_arm;
        DisturbanceBounds {
            linear: [0.0, 0.0, gravity],
            angular: [
                moment / inertia_diagonal[0],
                moment / inertia_diagonal[1],
                0.0,
            ],
        }
    }
}

/// The estimated accelerations the model misses: linear (m/s²), then angular (rad/s²), world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisturbanceEstimate {
    pub acceleration: [f64; 6],
}

snapshot_fields!(DisturbanceEstimate { acceleration });

impl DisturbanceEstimate {
    /// One update from the state the last solve `predicted` for now and the state `measured`
    /// now, with time constant `time_constant` (s); the result is clamped to `bounds`. Non-finite
    /// errors leave the estimate as it was.
    pub fn update(
        &mut self,
        predicted: &MpcState,
        measured: &MpcState,
        time_constant: f64,
        bounds: &DisturbanceBounds,
    ) {
        let angular = measured.angular_velocity() - predicted.angular_velocity();
        let linear = measured.com_velocity() - predicted.com_velocity();
        if !(angular.iter().chain(linear.iter()).all(|e| e.is_finite())) {
            return;
        }
        for a in 0..3 {
            let lin = self.acceleration[a] + linear[a] / time_constant;
            self.acceleration[a] = lin.clamp(-bounds.linear[a], bounds.linear[a]);
            let ang = self.acceleration[3 + a] + angular[a] / time_constant;
            self.acceleration[3 + a] = ang.clamp(-bounds.angular[a], bounds.angular[a]);
        }
    }

    pub fn reset(&mut self) {
        self.acceleration = [0.0; 6];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn state(omega: [f64; 3], v: [f64; 3]) -> MpcState {
        MpcState::from_parts(
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Vector3::from(omega),
            &Vector3::from(v),
        )
    }

    const WIDE: DisturbanceBounds = DisturbanceBounds {
        linear: [100.0; 3],
        angular: [100.0; 3],
    };

    #[test]
    fn a_constant_disturbance_is_found_with_the_time_constant() {
        // A model that misses a constant a* sees each one-step prediction off by (a* - a) dt.
        let (dt, tau): (f64, f64) = (1.0 / 30.0, 0.7);
        let truth = [0.3, -0.2, -2.0, 0.5, -1.0, 0.25];
        let mut d = DisturbanceEstimate::default();
        let steps = (tau / dt).round() as usize;
        for _ in 0..steps {
            let e: [f64; 6] = std::array::from_fn(|i| (truth[i] - d.acceleration[i]) * dt);
            let predicted = state([0.0; 3], [0.0; 3]);
            let measured = state([e[3], e[4], e[5]], [e[0], e[1], e[2]]);
            d.update(&predicted, &measured, tau, &WIDE);
        }
        // After one time constant: 1 - (1 - dt/tau)^n of the way, about 1 - 1/e.
        let reached = 1.0 - (1.0 - dt / tau).powi(steps as i32);
        assert!((reached - (1.0 - (-1.0f64).exp())).abs() < 0.01);
        for i in 0..6 {
            assert!(
                (d.acceleration[i] - reached * truth[i]).abs() < 1e-12,
                "{i}"
            );
        }
    }

    #[test]
    fn the_estimate_is_bounded_and_ignores_non_finite_errors() {
        let bounds = DisturbanceBounds::from_body(12.0, [0.05, 0.2, 0.2], 0.2, 9.81);
        assert_eq!(bounds.linear, [0.0, 0.0, 9.81]);
        assert!((bounds.angular[0] - 12.0 * 9.81 * 0.2 / 0.05).abs() < 1e-9);
        assert_eq!(bounds.angular[2], 0.0);
        let mut d = DisturbanceEstimate::default();
        let predicted = state([0.0; 3], [0.0; 3]);
        d.update(&predicted, &state([1e3; 3], [-1e3; 3]), 0.7, &bounds);
        // A push's horizontal error and a yaw error are not estimated; the weight and its moment are,
        // up to their bounds.
        assert_eq!(
            [d.acceleration[0], d.acceleration[1], d.acceleration[5]],
            [0.0; 3]
        );
        assert_eq!(d.acceleration[2], -bounds.linear[2]);
        assert_eq!(d.acceleration[3], bounds.angular[0]);
        assert_eq!(d.acceleration[4], bounds.angular[1]);
        let before = d;
        d.update(&predicted, &state([f64::NAN; 3], [0.0; 3]), 0.7, &bounds);
        assert_eq!(d, before);
        d.reset();
        assert_eq!(d.acceleration, [0.0; 6]);
    }
}
