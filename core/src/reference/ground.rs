//! The ground under the robot, estimated blind: the plane through the points where its feet last
//! stood.
//!
//! The controller has no terrain map. The lowest point each foot reached in its last stance lies on
//! the ground (the ground is what stopped it; see `FootState::ground_point` in locomotion.rs for
//! why not a later or an earlier point of the stance), so the least-squares plane
//! z = a + b x + c y through the four of them is the ground's height and slope under the robot
//! (four points over a rectangle of about a body length by a stance width: the fit is well
//! posed; two of them, a trot's diagonal, would not fix the plane). The base reference and the
//! footholds take their heights from it: on a 5° slope walked at 0.5 m/s the ground rises 4.4 cm
//! per second, and a reference height measured from z = 0 would fold the legs uphill and stretch
//! them downhill within a few strides.
//!
//! The plane is through the foot sphere centres, so it sits one foot radius above the ground;
//! heights are taken relative to where those centres are when the robot stands on flat ground at
//! z = 0, which on flat ground gives an offset of the stance feet's penetration (about a
//! millimetre) and nothing else. A step is not a plane: with the fore feet below a 3 cm step and
//! the hind feet above it, the fit reads a slope of about 5° and extrapolates it ahead.

use nalgebra::Vector3;

/// z = height + slope_x x + slope_y y (m, world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundPlane {
    pub height: f64,
    pub slope_x: f64,
    pub slope_y: f64,
}

impl GroundPlane {
    /// The level plane at height `z`.
    pub fn level(z: f64) -> Self {
        GroundPlane {
            height: z,
            slope_x: 0.0,
            slope_y: 0.0,
        }
    }

    /// The least-squares plane through `points` (world frame). If the points do not span a plane
    /// (collinear or coincident within a millimetre over the footprint), the level plane at their
    /// mean height.
    pub fn fit(points: &[Vector3<f64>]) -> Self {
        let n = points.len() as f64;
        let mean = points.iter().fold(Vector3::zeros(), |s, p| s + p) / n;
        // Normal equations in coordinates centred on the mean, so that the 2×2 slope block is
        // the footprint's spread and its determinant says whether the points span a plane.
        let (mut sxx, mut sxy, mut syy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in points {
            let (dx, dy, dz) = (p.x - mean.x, p.y - mean.y, p.z - mean.z);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
            sxz += dx * dz;
            syz += dy * dz;
        }
        let det = sxx * syy - sxy * sxy;
        if det <= MIN_FOOTPRINT_SPREAD || !det.is_finite() {
            return GroundPlane::level(mean.z);
        }
        let slope_x = (syy * sxz - sxy * syz) / det;
        let slope_y = (sxx * syz - sxy * sxz) / det;
        GroundPlane {
            height: mean.z - slope_x * mean.x - slope_y * mean.y,
            slope_x,
            slope_y,
        }
    }

    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.height + self.slope_x * x + self.slope_y * y
    }
}

/// Smallest determinant (m⁴) of the footprint's second moments for a plane fit: the points
/// spread less than a millimetre in some direction (1e-3 m squared, times 1e-3 m squared), the
/// slope is undetermined.
const MIN_FOOTPRINT_SPREAD: f64 = 1e-12;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// The plane's unit normal (pointing up).
    fn normal(plane: &GroundPlane) -> Vector3<f64> {
        Vector3::new(-plane.slope_x, -plane.slope_y, 1.0).normalize()
    }

    #[test]
    fn four_feet_on_a_slope_give_its_height_and_normal() {
        let slope = GroundPlane {
            height: 0.02,
            slope_x: (5.0f64).to_radians().tan(),
            slope_y: -0.01,
        };
        let feet: Vec<Vector3<f64>> = [(0.2, -0.13), (0.2, 0.13), (-0.2, -0.13), (-0.2, 0.13)]
            .iter()
            .map(|&(x, y)| Vector3::new(x + 1.0, y + 0.3, slope.height_at(x + 1.0, y + 0.3)))
            .collect();
        let fit = GroundPlane::fit(&feet);
        assert!((fit.height - slope.height).abs() < 1e-12);
        assert!((fit.slope_x - slope.slope_x).abs() < 1e-12);
        assert!((fit.slope_y - slope.slope_y).abs() < 1e-12);
        // The normal leans by the angle whose tangent is the steepest slope.
        let steepest = slope.slope_x.hypot(slope.slope_y);
        let tilt = normal(&fit).z.acos();
        assert!((tilt - steepest.atan()).abs() < 1e-12, "{tilt}");
    }

    #[test]
    fn the_fit_is_the_least_squares_plane() {
        // Off-plane points: compare with the normal equations solved directly.
        let feet = [
            Vector3::new(0.21, -0.12, 0.021),
            Vector3::new(0.19, 0.14, 0.018),
            Vector3::new(-0.2, -0.13, 0.024),
            Vector3::new(-0.22, 0.12, 0.019),
        ];
        let fit = GroundPlane::fit(&feet);
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for p in &feet {
            let row = Vector3::new(1.0, p.x, p.y);
            a += row * row.transpose();
            b += row * p.z;
        }
        let x = a.lu().solve(&b).unwrap();
        assert!((fit.height - x[0]).abs() < 1e-12);
        assert!((fit.slope_x - x[1]).abs() < 1e-12);
        assert!((fit.slope_y - x[2]).abs() < 1e-12);
    }

    #[test]
    fn collinear_feet_give_the_level_plane_at_their_mean_height() {
        let feet = [
            Vector3::new(0.2, 0.1, 0.03),
            Vector3::new(-0.2, -0.1, 0.01),
            Vector3::new(0.0, 0.0, 0.02),
            Vector3::new(0.2, 0.1, 0.03),
        ];
        assert_eq!(GroundPlane::fit(&feet), GroundPlane::level(0.0225));
    }
}
