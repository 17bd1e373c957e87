//! Bad data gets a clear error (file, line where there is one, what was expected), never a
//! panic: truncated BVH files, a clip with a different skeleton, an empty directory, a manifest
//! naming a missing clip, and broken database files.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::mocap::bvh::read_bvh;
use animal_gaits::mocap::{DatabaseOptions, MocapError, MotionDatabase};

fn build(dir: &std::path::Path, manifest: Option<&std::path::Path>) -> Result<(), MocapError> {
    MotionDatabase::build(dir, manifest, &DatabaseOptions::default()).map(|_| ())
}

/// The error of reading `text` as the BVH file `name` in the fresh scratch folder `folder`.
fn bvh_error(folder: &str, name: &str, text: &str) -> String {
    let file = support::scratch_dir(folder).join(name);
    std::fs::write(&file, text).unwrap();
    read_bvh(&file).unwrap_err().to_string()
}

#[test]
fn truncated_bvh_mid_row_names_file_line_and_expectation() {
    let text = support::synthetic_clip_text();
    let cut = text.len() / 2;
    // Cut in the middle of a line.
    let cut = cut + text[cut..].find(' ').unwrap();
    let dir = support::scratch_dir("truncated_mid_row");
    let file = dir.join("broken.bvh");
    std::fs::write(&file, &text[..cut]).unwrap();
    let line = text[..cut].lines().count();
    let e = read_bvh(&file).unwrap_err().to_string();
    assert!(e.contains("broken.bvh"), "{e}");
    assert!(
        e.contains(&format!(":{line}:")),
        "line {line} expected in: {e}"
    );
    assert!(e.contains("66 values"), "{e}");
    // The same error comes out of a database build, as an error.
    let e = build(&dir, None).unwrap_err();
    assert!(matches!(e, MocapError::Bvh(_)), "{e}");
}

#[test]
fn truncated_bvh_missing_rows_says_how_many() {
    let text = support::synthetic_clip_text();
    let keep: Vec<&str> = text.split_inclusive('\n').collect();
    let e = bvh_error(
        "truncated_rows",
        "short.bvh",
        &keep[..keep.len() - 100].concat(),
    );
    assert!(e.contains("short.bvh:"), "{e}");
    assert!(
        e.contains("1081 motion rows") && e.contains("after 981 rows"),
        "{e}"
    );
}

#[test]
fn truncated_bvh_in_the_hierarchy_says_end_of_file() {
    let text = support::synthetic_clip_text();
    let cut = text.find("JOINT LeftUpLeg").unwrap();
    let e = bvh_error("truncated_hierarchy", "head.bvh", &text[..cut + 10]);
    assert!(e.contains("head.bvh:") && e.contains("end of file"), "{e}");
}

#[test]
fn bad_number_names_the_channel() {
    let text = support::synthetic_clip_text().replacen("\r\n0 44 0 ", "\r\n0 4x4 0 ", 1);
    let e = bvh_error("bad_number", "nan.bvh", &text);
    assert!(
        e.contains("'4x4'") && e.contains("channel 2 of frame 1"),
        "{e}"
    );
}

#[test]
fn clip_with_a_different_skeleton_is_rejected() {
    let text = support::synthetic_clip_text();
    let dir = support::scratch_dir("different_skeleton");
    std::fs::write(dir.join("a.bvh"), &text).unwrap();
    // Same names and channels, one bone 2 cm longer.
    let other = text.replacen("OFFSET 0 -17 0", "OFFSET 0 -19 0", 1);
    assert_ne!(other, text);
    std::fs::write(dir.join("b.bvh"), other).unwrap();
    let e = build(&dir, None).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, MocapError::SkeletonMismatch { .. }), "{s}");
    assert!(
        s.contains("b.bvh") && s.contains("a.bvh") && s.contains("OFFSET"),
        "{s}"
    );

    // A clip without one of the feet.
    let dir = support::scratch_dir("missing_foot");
    std::fs::write(dir.join("a.bvh"), text.replace("RightHand", "RightPaw")).unwrap();
    let s = build(&dir, None).unwrap_err().to_string();
    assert!(s.contains("RightHand") && s.contains("a.bvh"), "{s}");
}

#[test]
fn empty_directory_is_an_error() {
    let dir = support::scratch_dir("empty");
    std::fs::write(dir.join("notes.txt"), "not a clip").unwrap();
    let e = build(&dir, None).unwrap_err();
    assert!(matches!(e, MocapError::EmptyDirectory { .. }), "{e}");
    assert!(e.to_string().contains("no .bvh files"), "{e}");
    // A directory that does not exist.
    let e = build(&dir.join("nope"), None).unwrap_err();
    assert!(matches!(e, MocapError::Io { .. }), "{e}");
}

#[test]
fn manifest_naming_a_missing_clip_is_an_error() {
    let dir = support::scratch_dir("manifest_missing");
    std::fs::write(dir.join("a.bvh"), support::synthetic_clip_text()).unwrap();
    let manifest = dir.join("manifest.csv");
    std::fs::write(
        &manifest,
        "clip,frames,category,usable_ranges\na.bvh,1081,locomotion,0-1081\nghost.bvh,10,locomotion,0-10\n",
    )
    .unwrap();
    let e = build(&dir, Some(&manifest)).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, MocapError::ManifestMissingClip { .. }), "{s}");
    assert!(
        s.contains("manifest.csv:3") && s.contains("ghost.bvh"),
        "{s}"
    );
}

#[test]
fn malformed_manifests_name_the_line() {
    let dir = support::scratch_dir("manifest_bad");
    std::fs::write(dir.join("a.bvh"), support::synthetic_clip_text()).unwrap();
    let manifest = dir.join("m.csv");
    let cases = [
        ("clip,category\na.bvh,locomotion\n", "usable_ranges"),
        (
            "clip,category,usable_ranges\na.bvh,locomotion,10-5\n",
            "m.csv:2",
        ),
        (
            "clip,category,usable_ranges\na.bvh,locomotion,0-5000\n",
            "past its 1081 frames",
        ),
        (
            "clip,category,usable_ranges\na.bvh,locomotion,\"0-10\n",
            "unterminated",
        ),
    ];
    for (text, expect) in cases {
        std::fs::write(&manifest, text).unwrap();
        let s = build(&dir, Some(&manifest)).unwrap_err().to_string();
        assert!(s.contains(expect), "{expect:?} not in: {s}");
    }
    // Only non-selected categories: nothing usable.
    std::fs::write(
        &manifest,
        "clip,category,usable_ranges\na.bvh,special,0-1081\n",
    )
    .unwrap();
    let e = build(&dir, Some(&manifest)).unwrap_err();
    assert!(matches!(e, MocapError::NoUsableFrames { .. }), "{e}");
}

#[test]
fn broken_database_files_are_rejected() {
    let db = support::synthetic_db();
    let bytes = db.to_bytes();
    let p = std::path::Path::new("x.agmm");
    let check = |b: &[u8], expect: &str| {
        let e = MotionDatabase::from_bytes(b, p).unwrap_err();
        let s = e.to_string();
        assert!(matches!(e, MocapError::Database { .. }), "{s}");
        assert!(
            s.contains("x.agmm") && s.contains(expect),
            "{expect:?} not in: {s}"
        );
    };
    check(b"", "magic");
    check(b"BVH HIERARCHY", "magic");
    let mut v = bytes.clone();
    v[8] = 99;
    check(&v, "format version 99");
    let mut v = bytes.clone();
    v[40] = 42; // feature dimension (after magic 8, version 4, frame time 8, five counts 20)
    check(&v, "feature dimension 42");
    check(&bytes[..bytes.len() / 2], "truncated");
    check(&bytes[..bytes.len() - 3], "");
    let mut v = bytes.clone();
    v.extend_from_slice(b"extra");
    check(&v, "unexpected bytes");
    // Every prefix fails cleanly (no panic).
    for cut in (0..bytes.len()).step_by(bytes.len() / 97 + 1) {
        assert!(MotionDatabase::from_bytes(&bytes[..cut], p).is_err());
    }
    // A file that does not exist.
    let e = MotionDatabase::load(std::path::Path::new("/nonexistent/db.agmm")).unwrap_err();
    assert!(matches!(e, MocapError::Io { .. }));
}
