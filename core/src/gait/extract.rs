//! Extraction of the gait plan from the blended (inertialized) dog motion: the footfall sequence
//! per foot, the base speed profile and the base height, then scaled to the robot by
//! [`super::transfer::GaitTransfer`].
//!
//! - **Contacts**: the [`ContactRule`] on each foot's world height and speed (dog units, speed
//!   by the central difference of the End Site position), then [`debounce`]: runs of stance or
//!   swing shorter than `min_run` frames that are bounded on both sides are flipped, shortest
//!   first.
//! - **Speed**: the velocity of the trunk centre (midpoint of hip and shoulder joints; the Hips
//!   root sits over the hind legs, 0.24 m behind it) expressed in the heading frame (spine-vector
//!   yaw), forward and sideways smoothed by a Gaussian of standard deviation `speed_sigma`
//!   frames, truncated at ±⌈3σ⌉ frames and renormalized at the ends of the buffer; the yaw rate
//!   (central difference of the unwrapped heading) by a running median of `turn_median` frames
//!   (isolated spikes), then a Gaussian of σ `turn_sigma` frames (dense jitter: on some MANN
//!   clips the heading jitters by ±0.1 rad from frame to frame, which a 5-frame median keeps).
//! - **Height**: the trunk-centre height with the same Gaussian.
//!
//! All filters run over the whole blended buffer (played context before the plan start,
//! horizon, and margin after it) and only the horizon is written out, so the plan's ends are
//! not distorted by the filters' edges.

use super::plan::PlanFrame;
use super::transfer::GaitTransfer;
use crate::mocap::features::ContactRule;
use crate::mocap::finite_difference;
use crate::mocap::skeleton::KeyPoints;
use crate::robot::NUM_LEGS;

/// Flip runs of equal values shorter than `min_run` that have neighbours on both sides, the
/// shortest first (so one-frame chatter is resolved before two-frame runs are judged); runs
/// touching the ends may be longer than what is seen and are kept.
pub fn debounce(x: &mut [bool], min_run: usize) {
    let n = x.len();
    loop {
        // The shortest interior run below min_run (the first of equals).
        let mut best: Option<(usize, usize)> = None;
        let mut i = 0;
        while i < n {
            let mut j = i;
            while j < n && x[j] == x[i] {
                j += 1;
            }
            if i > 0 && j < n && j - i < min_run && best.is_none_or(|(a, b)| j - i < b - a) {
                best = Some((i, j));
            }
            i = j;
        }
        match best {
            Some((a, b)) => x[a..b].iter_mut().for_each(|e| *e = !*e),
            None => return,
        }
    }
}

/// A normalized Gaussian kernel truncated at ±⌈3σ⌉ samples (σ = 0: the identity).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianKernel {
    weights: Vec<f64>,
}

impl GaussianKernel {
    pub fn new(sigma: f64) -> Self {
        if sigma <= 0.0 {
            return GaussianKernel { weights: vec![1.0] };
        }
        let half = (3.0 * sigma).ceil() as i64;
        let weights = (-half..=half)
            .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
            .collect();
        GaussianKernel { weights }
    }
    pub fn half_width(&self) -> usize {
        self.weights.len() / 2
    }
}

/// out[i] = Σ_k w_k·x[i+k] / Σ_k w_k over the samples that exist.
pub fn gaussian_filter(x: &[f64], kernel: &GaussianKernel, out: &mut [f64]) {
    let h = kernel.half_width() as i64;
    let n = x.len() as i64;
    for i in 0..n {
        let (mut s, mut w) = (0.0, 0.0);
        for (k, &wk) in kernel.weights.iter().enumerate() {
            let j = i + k as i64 - h;
            if j >= 0 && j < n {
                s += wk * x[j as usize];
                w += wk;
            }
        }
        out[i as usize] = s / w;
    }
}

/// Running median over `window` samples centred on each sample (shrunk at the ends);
/// `scratch` needs `window` entries.
pub fn median_filter(x: &[f64], window: usize, scratch: &mut [f64], out: &mut [f64]) {
    let n = x.len();
    let h = window / 2;
    for i in 0..n {
        let a = i.saturating_sub(h);
        let b = (i + h + 1).min(n);
        let m = b - a;
        let s = &mut scratch[..m];
        s.copy_from_slice(&x[a..b]);
        // Insertion sort: the window is a handful of samples.
        for p in 1..m {
            let mut q = p;
            while q > 0 && s[q - 1] > s[q] {
                s.swap(q - 1, q);
                q -= 1;
            }
        }
        out[i] = if m % 2 == 1 {
            s[m / 2]
        } else {
            0.5 * (s[m / 2 - 1] + s[m / 2])
        };
    }
}

/// Make a sequence of angles continuous (no jumps larger than π).
pub fn unwrap_angles(a: &mut [f64]) {
    use std::f64::consts::{PI, TAU};
    for i in 1..a.len() {
        let mut d = a[i] - a[i - 1];
        while d > PI {
            d -= TAU;
        }
        while d < -PI {
            d += TAU;
        }
        a[i] = a[i - 1] + d;
    }
}

/// Extraction settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtractionSettings {
    pub contact_rule: ContactRule,
    /// Shortest stance or swing run kept (frames).
    pub min_run: usize,
    /// Gaussian σ for forward and sideways speed and for height (frames).
    pub speed_sigma: f64,
    /// Median window for the yaw rate (frames, odd).
    pub turn_median: usize,
    /// Gaussian σ applied to the yaw rate after the median (frames).
    pub turn_sigma: f64,
}

/// Preallocated buffers of the extraction for a blended buffer of fixed length.
#[derive(Debug, Clone)]
pub struct Extractor {
    settings: ExtractionSettings,
    kernel: GaussianKernel,
    turn_kernel: GaussianKernel,
    heading: Vec<f64>,
    raw: [Vec<f64>; 4],
    filtered: [Vec<f64>; 4],
    contacts: [Vec<bool>; NUM_LEGS],
    scratch: Vec<f64>,
}

impl Extractor {
    pub fn new(len: usize, settings: ExtractionSettings) -> Self {
        let v = || vec![0.0; len];
        Extractor {
            settings,
            kernel: GaussianKernel::new(settings.speed_sigma),
            turn_kernel: GaussianKernel::new(settings.turn_sigma),
            heading: v(),
            raw: [v(), v(), v(), v()],
            filtered: [v(), v(), v(), v()],
            contacts: std::array::from_fn(|_| vec![false; len]),
            scratch: vec![0.0; settings.turn_median.max(1)],
        }
    }

    /// Frames of context the filters want on each side of the output.
    pub fn margin(settings: &ExtractionSettings) -> usize {
        GaussianKernel::new(settings.speed_sigma)
            .half_width()
            .max(GaussianKernel::new(settings.turn_sigma).half_width() + settings.turn_median / 2)
            .max(settings.min_run)
            + 1
    }

    /// Extract from `keys` (the blended buffer, one entry per frame at `dt`) the plan frames for
    /// buffer indices `first..first + out.len()`, scaled to the robot.
    pub fn extract(
        &mut self,
        keys: &[KeyPoints],
        dt: f64,
        first: usize,
        transfer: &GaitTransfer,
        out: &mut [PlanFrame],
    ) {
        let n = keys.len();
        for (h, k) in self.heading.iter_mut().zip(keys) {
            *h = k.heading;
        }
        unwrap_angles(&mut self.heading[..n]);
        let [vx, vy, wz, height] = &mut self.raw;
        for i in 0..n {
            let v = finite_difference(n, i, dt, |j| keys[j].trunk_centre);
            let (s, c) = self.heading[i].sin_cos();
            vx[i] = c * v.x + s * v.y;
            vy[i] = -s * v.x + c * v.y;
            wz[i] = finite_difference(n, i, dt, |j| self.heading[j]);
            height[i] = keys[i].trunk_centre.z;
        }
        let [fvx, fvy, fwz, fh] = &mut self.filtered;
        gaussian_filter(&vx[..n], &self.kernel, &mut fvx[..n]);
        gaussian_filter(&vy[..n], &self.kernel, &mut fvy[..n]);
        gaussian_filter(&height[..n], &self.kernel, &mut fh[..n]);
        // Median into the raw buffer's place is not possible (it reads a window): go through
        // the filtered buffer, then Gaussian back into it from the raw one.
        median_filter(
            &wz[..n],
            self.settings.turn_median.max(1),
            &mut self.scratch,
            &mut fwz[..n],
        );
        wz[..n].copy_from_slice(&fwz[..n]);
        gaussian_filter(&wz[..n], &self.turn_kernel, &mut fwz[..n]);
        for leg in 0..NUM_LEGS {
            let c = &mut self.contacts[leg];
            for i in 0..n {
                let speed = finite_difference(n, i, dt, |j| keys[j].feet[leg]).norm();
                c[i] = self
                    .settings
                    .contact_rule
                    .contact(keys[i].feet[leg].z, speed);
            }
            debounce(&mut c[..n], self.settings.min_run);
        }
        for (o, f) in out.iter_mut().zip(first..) {
            *o = PlanFrame {
                contact: std::array::from_fn(|leg| self.contacts[leg][f]),
                speed: transfer.speed_to_robot([fvx[f], fvy[f], fwz[f]]),
                base_height: transfer.height_to_robot(fh[f]),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debounce_removes_short_interior_runs() {
        let mut x = [
            true, true, false, true, true, true, false, false, false, true,
        ];
        debounce(&mut x, 3);
        assert_eq!(
            x,
            [true, true, true, true, true, true, false, false, false, true]
        );
        // Shortest first: the single frame at 12 goes before the pair at 10..12.
        let b = |s: &str| s.bytes().map(|c| c == b'1').collect::<Vec<bool>>();
        let mut z = b("1110111000110111");
        debounce(&mut z, 3);
        assert_eq!(z, b("1111111000111111"));
        // Edge runs are kept even when short.
        let mut y = [false, true, true, true, false];
        debounce(&mut y, 3);
        assert_eq!(y, [false, true, true, true, false]);
    }

    #[test]
    fn gaussian_keeps_constants_and_median_removes_spikes() {
        let k = GaussianKernel::new(7.0);
        assert_eq!(k.half_width(), 21);
        let x = vec![2.5; 50];
        let mut out = vec![0.0; 50];
        gaussian_filter(&x, &k, &mut out);
        assert!(out.iter().all(|v| (v - 2.5).abs() < 1e-12));
        let mut y = vec![1.0; 20];
        y[7] = 50.0;
        y[8] = -50.0;
        let mut s = vec![0.0; 5];
        median_filter(&y, 5, &mut s, &mut out[..20]);
        assert!(out[..20].iter().all(|v| (v - 1.0).abs() < 1e-12));
    }

    #[test]
    fn unwrap() {
        let mut a = [3.0, -3.0, -2.9];
        unwrap_angles(&mut a);
        assert!((a[1] - (std::f64::consts::TAU - 3.0)).abs() < 1e-12);
    }
}
