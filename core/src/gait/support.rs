//! Support filter: the contact schedule a robot can balance on with the SRB MPC.
//!
//! A dog's footfalls include moments on fewer than two feet: the flight phases of its flying
//! trot at the top of the ramp, and single-foot moments in its pace-to-trot transitions (on
//! the MANN clips, transferred to Aliengo: 78 such moments, 3.6 s of the 0 -> 0.9 m/s ramp, the
//! longest 0.25 s on one hind foot). On one foot or none the convex MPC has no force that holds
//! both the height and the pitch, and the trunk pitches over: in MuJoCo, Aliengo fell 0.3 s into
//! that 0.25 s single-foot moment. Turning on the spot, the dog also lifts both front feet
//! (on the MANN clips at 0.3 m/s and 0.5 rad/s: Aliengo stood on its hind pair, pitched forward
//! and fell at 5.9 s of the turn scenario). Wherever a frame would have fewer than
//! [`MIN_SUPPORT_FEET`] feet down, or no front or no hind foot down, the filter, frame by frame
//! and among the feet that would complete the support:
//!
//! 1. lands the foot that has swung longest, if it has swung at least the minimum swing time
//!    (its swing ends early, the flight phase of a flying trot disappears);
//! 2. otherwise keeps a foot that is lifting off in this frame on the ground one frame longer.
//!
//! Landing first keeps stances short: holding a foot down instead lengthens its stance beyond
//! what its foothold was planned for, and the trunk carries the hip away from it. The footfall
//! order (which gait it is) is kept; only swings get shorter.
//!
//! Then swings shorter than [`MIN_FLOWN_SWING_TIME`] are dropped (the foot stays down): a
//! swing curve that lifts the foot and sets it down again in a few frames needs accelerations
//! the legs cannot give, and the foot strikes the ground while the WBC still flies it.

use super::plan::PlanFrame;
use crate::robot::NUM_LEGS;

/// Fewest feet on the ground that the filter allows: two, the pairs of a trot or a pace, on
/// which the MPC can hold the trunk (two points of support span a line, and the forces' moments
/// about the COM can then balance gravity's pitch and roll components along that line). With
/// two or more, one of them must be a front foot and one a hind foot: a front or a hind pair
/// alone is a line half a body length from the COM, beside which the trunk pitches over.
pub const MIN_SUPPORT_FEET: usize = 2;

/// Shortest swing the filter ends early (s of the dog's motion: plan frames at the capture rate,
/// which a robot with `robot_seconds_per_dog_second` s flies in s times as long): 0.25 s, the Aliengo/Laikago
/// trot's swing (period 0.5 s, duty 0.5), the one the walking tests prove the swing trajectories
/// and the WBC can fly.
pub const MIN_SWING_TIME: f64 = 0.25;

/// Swings shorter than this (s of the dog's motion, as above) are not flown. On the MANN ramp
/// the planned swings last 13 to 21 frames (0.22 to 0.35 s); the few under 6 frames (0.1 s) are 2 to 5 frames long, left by
/// the 3-frame debouncing of the dog's contacts and by the holds above, with nothing between 5
/// and 8 frames: 0.1 s separates them from real steps.
pub const MIN_FLOWN_SWING_TIME: f64 = 0.1;

/// Front legs in the leg order FR, FL, RR, RL.
fn is_front(leg: usize) -> bool {
    leg < 2
}

/// Which feet could complete a frame's support, or None if it has it: fewer than
/// `min_support` feet down wants any foot; with `min_support` of two or more, feet down only
/// in front (or only behind) want a hind (front) foot.
fn missing_support(contact: &[bool; NUM_LEGS], min_support: usize) -> Option<fn(usize) -> bool> {
    let down = contact.iter().filter(|&&c| c).count();
    if down < min_support {
        return Some(|_| true);
    }
    if min_support >= 2 {
        let front = (0..NUM_LEGS).any(|l| contact[l] && is_front(l));
        let hind = (0..NUM_LEGS).any(|l| contact[l] && !is_front(l));
        if !front {
            return Some(is_front);
        }
        if !hind {
            return Some(|l| !is_front(l));
        }
    }
    None
}

/// Make every frame of `frames` have at least `min_support` feet on the ground (where the
/// rules above can). `context` holds the frames just before `frames[0]`, already published,
/// so not changed: they give each foot's swing so far. `min_swing_frames` is the shortest
/// swing that may be ended early.
pub fn ensure_support(
    context: &[PlanFrame],
    frames: &mut [PlanFrame],
    min_support: usize,
    min_swing_frames: usize,
    min_flown_swing_frames: usize,
) {
    // Frames each foot has been in the air before the current frame.
    let mut swing_age = [0usize; NUM_LEGS];
    for f in context {
        for (age, &c) in swing_age.iter_mut().zip(&f.contact) {
            *age = if c { 0 } else { *age + 1 };
        }
    }
    let mut before = context.last().map(|f| f.contact);
    for i in 0..frames.len() {
        while let Some(wanted) = missing_support(&frames[i].contact, min_support) {
            let landing = (0..NUM_LEGS)
                .filter(|&l| wanted(l) && !frames[i].contact[l] && swing_age[l] >= min_swing_frames)
                .max_by_key(|&l| swing_age[l]);
            let lifting = before.and_then(|prev| {
                (0..NUM_LEGS).find(|&l| wanted(l) && prev[l] && !frames[i].contact[l])
            });
            if let Some(leg) = landing {
                // It lands now and stays down until its planned touch-down.
                for f in frames[i..].iter_mut() {
                    if f.contact[leg] {
                        break;
                    }
                    f.contact[leg] = true;
                }
            } else if let Some(leg) = lifting {
                frames[i].contact[leg] = true;
            } else {
                break;
            }
        }
        for (age, &c) in swing_age.iter_mut().zip(&frames[i].contact) {
            *age = if c { 0 } else { *age + 1 };
        }
        before = Some(frames[i].contact);
    }
    drop_short_swings(context, frames, min_flown_swing_frames);
}

/// Keep the feet down through swings shorter than `min_frames` that start and end inside
/// `frames` (a swing under way in `context` is already being flown).
fn drop_short_swings(context: &[PlanFrame], frames: &mut [PlanFrame], min_frames: usize) {
    for leg in 0..NUM_LEGS {
        let mut down_before = context.last().is_none_or(|f| f.contact[leg]);
        let mut i = 0;
        while i < frames.len() {
            if frames[i].contact[leg] {
                down_before = true;
                i += 1;
                continue;
            }
            let end = (i..frames.len())
                .find(|&j| frames[j].contact[leg])
                .unwrap_or(frames.len());
            if down_before && end < frames.len() && end - i < min_frames {
                for f in &mut frames[i..end] {
                    f.contact[leg] = true;
                }
            }
            down_before = false;
            i = end;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(patterns: &[&str]) -> Vec<PlanFrame> {
        patterns
            .iter()
            .map(|p| PlanFrame {
                contact: std::array::from_fn(|k| p.as_bytes()[k] == b'X'),
                ..Default::default()
            })
            .collect()
    }

    fn patterns(f: &[PlanFrame]) -> Vec<String> {
        f.iter()
            .map(|f| {
                f.contact
                    .iter()
                    .map(|&c| if c { 'X' } else { '.' })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn a_flight_phase_ends_with_an_early_landing() {
        // Flying trot: FL+RR have swung 3 frames when FR+RL lift off; they land at once
        // (the longest swing first, then the other), and stay down.
        let context = frames(&["X..X", "X..X", "X..X"]);
        let mut f = frames(&["....", "....", ".XX.", ".XX."]);
        ensure_support(&context, &mut f, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&f), [".XX.", ".XX.", ".XX.", ".XX."]);
    }

    #[test]
    fn a_young_swing_is_not_cut_short_and_the_lifting_foot_waits() {
        // RR alone after FL and RL lift while FR has swung one frame: FL stays down until FR
        // has swung 3 frames, then FR lands and FL lifts.
        let context = frames(&["XXXX", ".XXX"]);
        let mut f = frames(&["..X.", "..X.", "..X.", "..X.", "X.X."]);
        ensure_support(&context, &mut f, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&f), [".XX.", ".XX.", "X.X.", "X.X.", "X.X."]);
    }

    #[test]
    fn a_hind_pair_alone_gets_a_front_foot() {
        // Both front feet lift while the hind pair stands: FL has swung 3 frames and lands;
        // in the next case no front foot has swung long enough, so FR (lifting off) stays down.
        let context = frames(&["X.XX", "X.XX", "X.XX"]);
        let mut f = frames(&["..XX", "..XX", ".XXX"]);
        ensure_support(&context, &mut f, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&f), [".XXX", ".XXX", ".XXX"]);
        let context = frames(&["XXXX", "XXXX"]);
        let mut g = frames(&["..XX", "..XX"]);
        ensure_support(&context, &mut g, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&g), ["X.XX", "X.XX"]);
        // A front pair alone wants a hind foot in the same way.
        let context = frames(&["XXX.", "XXX.", "XXX."]);
        let mut h = frames(&["XX..", "XX.X"]);
        ensure_support(&context, &mut h, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&h), ["XX.X", "XX.X"]);
    }

    #[test]
    fn supported_frames_are_untouched() {
        // Walk and pace frames (two or more feet) pass unchanged.
        let mut g = frames(&["X.XX", "X.X.", ".X.X", "XXX."]);
        let before = patterns(&g);
        ensure_support(&frames(&["XXXX"]), &mut g, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&g), before);
        // Without context nothing is lifting off in the first frame and nothing has swung.
        let mut h = frames(&["...X", "...X"]);
        ensure_support(&[], &mut h, MIN_SUPPORT_FEET, 3, 0);
        assert_eq!(patterns(&h), ["...X", "...X"]);
    }

    #[test]
    fn short_swings_are_dropped_unless_already_under_way_or_unfinished() {
        // FR: a 1-frame swing (dropped) and a 2-frame one (kept); FL: a swing under way in the
        // context (kept although short); RR and RL: swings that run past the end (kept).
        let context = frames(&["XXXX", "X.XX"]);
        let mut f = frames(&[
            "X.XX", "XXXX", ".XXX", "XXXX", "..XX", "..XX", "X.X.", "XX..",
        ]);
        ensure_support(&context, &mut f, 0, 99, 2);
        assert_eq!(
            patterns(&f),
            ["X.XX", "XXXX", "XXXX", "XXXX", "..XX", "..XX", "X.X.", "XX.."]
        );
    }
}
