//! The BVH reader and the skeleton's forward kinematics: exact values on a tiny hand-written
//! file, and the MANN conventions (root OFFSET quirk, axes, feet) checked on the real clips.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::mocap::bvh::{parse_bvh, read_bvh, Channel};
use animal_gaits::mocap::skeleton::{FkScratch, Skeleton};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// Every joint the planner needs, ZXY channels, CRLF endings and a ROOT OFFSET that must be
/// ignored. Frame 0: rest pose at (100, 50, 200) cm. Frame 1: root turned 90° about BVH Y (up),
/// LeftUpLeg 90° about its Z.
const TINY: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 500 500 500
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET -40 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftArm
    {
      OFFSET 0 -5 5
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftHand
      {
        OFFSET 0 -30 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -5 0
        }
      }
    }
    JOINT RightArm
    {
      OFFSET 0 -5 -5
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightHand
      {
        OFFSET 0 -30 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -5 0
        }
      }
    }
  }
  JOINT LeftUpLeg
  {
    OFFSET 0 -5 5
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftFoot
    {
      OFFSET 0 -30 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 -10 0
      }
    }
  }
  JOINT RightUpLeg
  {
    OFFSET 0 -5 -5
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightFoot
    {
      OFFSET 0 -30 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 -10 0
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0166667
100 50 200 0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0
100 50 200 0 0 90  0 0 0  0 0 0  0 0 0  0 0 0  0 0 0  90 0 0  0 0 0  0 0 0  0 0 0
";

fn tiny() -> String {
    TINY.replace('\n', "\r\n")
}

fn key_points(sk: &Skeleton, row: &[f64]) -> animal_gaits::mocap::skeleton::KeyPoints {
    let mut root = Vector3::zeros();
    let mut rot = vec![UnitQuaternion::identity(); sk.num_joints()];
    sk.pose_from_row(row, &mut root, &mut rot);
    FkScratch::new(sk.num_joints()).key_points(sk, &root, &rot)
}

fn close(a: &Vector3<f64>, b: [f64; 3]) -> bool {
    (a - Vector3::from(b)).norm() < 1e-9
}

#[test]
fn tiny_file_forward_kinematics_is_exact() {
    let bvh = parse_bvh(&tiny(), Path::new("tiny.bvh")).unwrap();
    assert_eq!(bvh.num_channels, 33);
    assert_eq!(bvh.joints[0].channels[3], Channel::Zrotation);
    let sk = Skeleton::from_bvh(&bvh).unwrap();
    // Frame 0. World = (x, -z, y)_bvh / 100; the ROOT OFFSET (500, 500, 500) is not added.
    let k = key_points(&sk, bvh.frame(0));
    assert!(close(&k.root, [1.0, -2.0, 0.5]), "{:?}", k.root);
    // FR, FL, RR, RL = RightHand, LeftHand, RightFoot, LeftFoot End Sites.
    assert!(close(&k.feet[0], [0.6, -1.95, 0.1]), "{:?}", k.feet[0]);
    assert!(close(&k.feet[1], [0.6, -2.05, 0.1]), "{:?}", k.feet[1]);
    assert!(close(&k.feet[2], [1.0, -1.95, 0.05]), "{:?}", k.feet[2]);
    assert!(close(&k.feet[3], [1.0, -2.05, 0.05]), "{:?}", k.feet[3]);
    // Spine vector from the hip joints to the shoulder joints points along world -x.
    assert!((k.heading.abs() - std::f64::consts::PI).abs() < 1e-9);
    assert!(close(&k.trunk_centre, [0.8, -2.0, 0.45]));

    // Frame 1: BVH Yrotation (up) 90° is +90° of yaw about world z; the LeftUpLeg's
    // Zrotation 90° swings the leg from straight down to BVH +X (the tail side).
    let k = key_points(&sk, bvh.frame(1));
    assert!(
        (k.heading - (-std::f64::consts::FRAC_PI_2)).abs() < 1e-9,
        "{}",
        k.heading
    );
    assert!(close(&k.feet[3], [1.05, -1.6, 0.45]), "{:?}", k.feet[3]);
    assert!(close(&k.feet[2], [0.95, -2.0, 0.05]), "{:?}", k.feet[2]);
}

#[test]
fn crlf_and_lf_files_parse_identically() {
    let a = parse_bvh(&tiny(), Path::new("a.bvh")).unwrap();
    let b = parse_bvh(TINY, Path::new("a.bvh")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn channel_order_is_read_per_joint() {
    // Swap the order for one joint: X first. The same angles then give another rotation.
    let text = tiny().replacen(
        "OFFSET 0 -5 5\r\n    CHANNELS 3 Zrotation Xrotation Yrotation",
        "OFFSET 0 -5 5\r\n    CHANNELS 3 Xrotation Zrotation Yrotation",
        1,
    );
    let bvh = parse_bvh(&text, Path::new("o.bvh")).unwrap();
    let j = bvh.joint_index("LeftUpLeg").unwrap();
    assert_eq!(
        bvh.joints[j].channels,
        [Channel::Xrotation, Channel::Zrotation, Channel::Yrotation]
    );
    let sk = Skeleton::from_bvh(&bvh).unwrap();
    // Frame 1 has 90 in LeftUpLeg's first channel, now X: the leg swings sideways, not back.
    let k = key_points(&sk, bvh.frame(1));
    assert!((k.feet[3].z - 0.45).abs() < 1e-9);
    assert!(!close(&k.feet[3], [1.05, -1.6, 0.45]));
}

#[test]
fn the_synthetic_clips_use_the_mann_layout() {
    for e in std::fs::read_dir(support::data_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "bvh") {
            continue;
        }
        let bvh = read_bvh(&p).unwrap();
        assert_eq!(bvh.num_channels, 66, "{}", p.display());
        assert_eq!(bvh.joints.len(), 21);
        assert!((bvh.frame_time - 1.0 / 60.0).abs() < 1e-6);
        Skeleton::from_bvh(&bvh).unwrap();
    }
}

/// All 42 MANN clips parse, share one skeleton layout (66 channels, 21 joints) and 60 fps.
#[test]
fn every_mann_clip_parses() {
    let Some((dir, _)) = support::mann() else {
        return;
    };
    let mut reference: Option<Skeleton> = None;
    let mut n = 0;
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
        .collect();
    paths.sort();
    for p in paths {
        let bvh = read_bvh(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(bvh.num_channels, 66);
        assert_eq!(bvh.joints.len(), 21);
        assert!((bvh.frame_time - 1.0 / 60.0).abs() < 1e-6);
        let sk = Skeleton::from_bvh(&bvh).unwrap();
        match &reference {
            Some(r) => r.check_same_layout(&sk).unwrap(),
            None => reference = Some(sk),
        }
        n += 1;
    }
    assert!(n >= 40, "only {n} clips");
}

/// The root OFFSET quirk and the axes, on real data: stance feet rest on the floor (z ≈ 0), the
/// trunk centre is at the dog's height, and the heading points along the direction of travel.
#[test]
fn mann_conventions_hold_on_a_walking_clip() {
    let Some((dir, _)) = support::mann() else {
        return;
    };
    // D1_ex01: stand, then a straight pace at about 1 m/s. Its ROOT OFFSET is (71.8, 47.5, 353.5)
    // cm, so adding it would lift the dog by 0.48 m.
    let bvh = read_bvh(&dir.join("D1_ex01_KAN01_001.bvh")).unwrap();
    let sk = Skeleton::from_bvh(&bvh).unwrap();
    let keys: Vec<_> = (0..bvh.num_frames)
        .map(|i| key_points(&sk, bvh.frame(i)))
        .collect();
    for leg in 0..4 {
        let mut z: Vec<f64> = keys.iter().map(|k| k.feet[leg].z).collect();
        z.sort_by(f64::total_cmp);
        let p2 = z[z.len() / 50];
        assert!(
            (-0.02..0.03).contains(&p2),
            "foot {leg}: 2nd percentile height {p2}"
        );
    }
    let mut h: Vec<f64> = keys.iter().map(|k| k.trunk_centre.z).collect();
    h.sort_by(f64::total_cmp);
    let median = h[h.len() / 2];
    assert!(
        (0.33..0.43).contains(&median),
        "trunk centre height {median}"
    );
    // Heading vs direction of travel where the dog moves faster than 0.6 m/s.
    let (mut agree, mut total) = (0, 0);
    for i in 10..keys.len() - 10 {
        let d = keys[i + 10].trunk_centre - keys[i - 10].trunk_centre;
        let speed = d.xy().norm() * 3.0;
        if speed > 0.6 {
            let along = d.x * keys[i].heading.cos() + d.y * keys[i].heading.sin();
            total += 1;
            if along > 0.9 * d.xy().norm() {
                agree += 1;
            }
        }
    }
    assert!(total > 200, "{total}");
    assert!(agree as f64 > 0.9 * total as f64, "{agree} of {total}");
}
