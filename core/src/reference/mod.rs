//! Reference trajectories (paper §III-A): the base by integrating the speed profile, footholds by
//! the Raibert heuristic (eq. 1), and swing-foot trajectories, over a 0.7 s horizon.

pub mod base;
pub mod foothold;
pub mod ground;
pub mod lateral_sway;
pub mod swing;
