//! The lateral sway that the planned support can carry, by the linear inverted pendulum (LIP).
//!
//! With the centre of pressure (CoP) at lateral offset d from the base path (the mean of the
//! stance feet's offsets), the COM's lateral offset e obeys ë = ω² (e − d), ω = sqrt(g / h).
//! With lateral pairs in stance (walk, pace) d sits a half stance width to one side: a COM kept on
//! the path then falls away from the support within 1/ω (0.17 s for the A1), and forces alone
//! cannot hold it there (feet on one line carry no moment about that line). The COM must sway
//! over each support in turn, as a dog's does.
//!
//! Its exact solution splits into the divergent component ξ = e + ė/ω, with ξ̇ = ω (ξ − d), and
//! the convergent one ζ = e − ė/ω, with ζ̇ = −ω (ζ − d); for a CoP held over each step of dt:
//!     ξ_k = d_k + (ξ_{k+1} − d_k) e^{−ω dt}   (backward: the bounded solution; ξ_N = d_beyond)
//!     ζ_{k+1} = d_k + (ζ_k − d_k) e^{−ω dt}   (forward, from e_0 = 0: the base path starts at
//!                                              the measured trunk, so ζ_0 = −ξ_0)
//!     e_k = (ξ_k + ζ_k) / 2,  ė_k = ω (ξ_k − ζ_k) / 2.
//! Beyond the horizon the CoP is `d_beyond`, held: the caller's estimate of where the footholds
//! not yet planned put it (its weight is e^{−ω T}: 0.015 for the A1, 0.034 for Aliengo over the
//! 0.7 s horizon).

/// The LIP's lateral COM offsets `offset[k]` (m) and rates `rate[k]` (m/s), k = 0..=N, from the
/// base path, for the CoP offsets `support[k]` held over step k (N steps of `dt` s) and
/// `beyond` after them, with pendulum rate `omega` (1/s). `offset` and `rate` have N + 1
/// entries; `offset[0]` is 0.
pub fn lip_lateral_sway(
    support: &[f64],
    beyond: f64,
    dt: f64,
    omega: f64,
    offset: &mut [f64],
    rate: &mut [f64],
) {
    let n = support.len();
    debug_assert!(offset.len() == n + 1 && rate.len() == n + 1);
    if n == 0 {
        offset.fill(0.0);
        rate.fill(0.0);
        return;
    }
    let decay = (-omega * dt).exp();
    // Backward pass: the divergent component at each step, kept in `rate` until the forward pass.
    let mut xi = beyond;
    rate[n] = xi;
    for k in (0..n).rev() {
        xi = support[k] + (xi - support[k]) * decay;
        rate[k] = xi;
    }
    let mut zeta = -rate[0];
    for k in 0..=n {
        let xi = rate[k];
        offset[k] = 0.5 * (xi + zeta);
        rate[k] = 0.5 * omega * (xi - zeta);
        if k < n {
            zeta = support[k] + (zeta - support[k]) * decay;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_centred_support_gives_no_sway() {
        let (mut e, mut r) = ([1.0; 22], [1.0; 22]);
        lip_lateral_sway(&[0.0; 21], 0.0, 1.0 / 30.0, 6.0, &mut e, &mut r);
        assert!(e.iter().chain(&r).all(|&x| x == 0.0));
    }

    #[test]
    fn the_com_sways_towards_each_support_in_turn_and_stays_bounded() {
        // A pace: 0.3 s on the left feet (d = +3 cm), 0.3 s on the right, over 0.7 s at 30 Hz.
        let dt = 1.0 / 30.0;
        let d: Vec<f64> = (0..21)
            .map(|k| if (k / 9) % 2 == 0 { 0.03 } else { -0.03 })
            .collect();
        let (mut e, mut r) = ([0.0; 22], [0.0; 22]);
        lip_lateral_sway(&d, 0.0, dt, 6.0, &mut e, &mut r);
        // It starts towards the first support, and it never goes beyond a support.
        assert!(r[0] > 0.0 && e[3] > 0.0, "{r:?}");
        assert!(e.iter().all(|x| x.abs() <= 0.03), "{e:?}");
        // Before the right feet take over it is already moving right.
        assert!(r[8] < 0.0, "{r:?}");
        // The pendulum's own law holds between the passes: ë ≈ ω² (e − d) in the interior.
        for k in 2..18 {
            let acc = (r[k + 1] - r[k - 1]) / (2.0 * dt);
            let lip = 36.0 * (e[k] - d[k]);
            if (k % 9) > 1 && (k % 9) < 8 {
                assert!(
                    (acc - lip).abs() < 0.25 * lip.abs().max(0.05),
                    "{k}: {acc} vs {lip}"
                );
            }
        }
    }
}
