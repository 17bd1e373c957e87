//! Malformed URDFs get an error naming the file, the line and what was expected.

use animal_gaits::robot::error::RobotError;
use animal_gaits::RobotModel;
use std::path::{Path, PathBuf};

fn a1_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/a1.urdf"))
        .expect("robots/a1.urdf")
}

/// Write `text` to a fresh file under target/ and load it.
fn load(name: &str, text: &str) -> (PathBuf, Result<RobotModel, RobotError>) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf_errors");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let result = RobotModel::from_urdf_file(&path);
    (path, result)
}

/// 1-based line of the first occurrence of `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("fixture has no {needle}"));
    text[..at].matches('\n').count() + 1
}

fn expect_error(name: &str, text: &str, line: usize, fragments: &[&str]) {
    let (path, result) = load(name, text);
    let message = result.expect_err("the URDF should be rejected").to_string();
    let prefix = format!("{}:{line}:", path.display());
    assert!(
        message.starts_with(&prefix),
        "error should start with '{prefix}', got: {message}"
    );
    for f in fragments {
        assert!(
            message.contains(f),
            "error should mention '{f}', got: {message}"
        );
    }
}

#[test]
fn the_shipped_robots_load() {
    for name in ["a1", "aliengo", "laikago"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{name}.urdf"));
        let model = RobotModel::from_urdf_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.joint_names.len(), 12);
        assert_eq!(model.feet[3].name, "RL_foot");
    }
}

#[test]
fn link_without_inertial_is_named() {
    let text = a1_text();
    let start = text.find("<link name=\"FR_calf\">").unwrap();
    let open = start + text[start..].find("<inertial>").unwrap();
    let close = open + text[open..].find("</inertial>").unwrap() + "</inertial>".len();
    let broken = format!("{}{}", &text[..open], &text[close..]);
    let line = line_of(&broken, "<link name=\"FR_calf\">");
    expect_error(
        "no_inertial.urdf",
        &broken,
        line,
        &["link 'FR_calf'", "no <inertial>", "expected"],
    );
}

#[test]
fn unknown_leg_joint_is_named() {
    let text = a1_text().replace("\"FR_calf_joint\"", "\"FR_knee_joint\"");
    let line = line_of(&text, "<joint name=\"FR_knee_joint\"");
    expect_error(
        "unknown_joint.urdf",
        &text,
        line,
        &["unknown joint 'FR_knee_joint'", "expected"],
    );
}

#[test]
fn missing_leg_joint_is_named() {
    // Drop the whole RL leg (its links, joints and transmissions), so the tree stays connected.
    let text = a1_text();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut cut: Vec<std::ops::Range<usize>> = doc
        .root_element()
        .children()
        .filter(|n| n.is_element() && n.attribute("name").is_some_and(|a| a.starts_with("RL_")))
        .map(|n| n.range())
        .collect();
    cut.sort_by_key(|r| std::cmp::Reverse(r.start));
    let mut kept = text.clone();
    for r in cut {
        kept.replace_range(r, "");
    }
    assert!(!kept.contains("<joint name=\"RL_hip_joint\""));
    let line = line_of(&kept, "<robot ");
    expect_error(
        "missing_joint.urdf",
        &kept,
        line,
        &["missing joint 'RL_hip_joint'", "expected"],
    );
}

#[test]
fn continuous_joint_is_rejected() {
    let text = a1_text();
    let at = text.find("<joint name=\"FL_thigh_joint\"").unwrap();
    let end = at + text[at..].find('>').unwrap();
    let head = text[at..end].replace("type=\"revolute\"", "type=\"continuous\"");
    let broken = format!("{}{}{}", &text[..at], head, &text[end..]);
    let line = line_of(&broken, "<joint name=\"FL_thigh_joint\"");
    expect_error(
        "continuous.urdf",
        &broken,
        line,
        &[
            "joint 'FL_thigh_joint'",
            "continuous",
            "expected 'revolute'",
        ],
    );
}

#[test]
fn non_xml_file_is_rejected() {
    let text = "<robot name=\"x\">\n  <link name=\"trunk\">\n  </robot>\n";
    expect_error("not_xml.urdf", text, 3, &["not well-formed XML"]);
    let (path, result) = load("binary.urdf", "\u{1}\u{2} this is not a URDF");
    let message = result.unwrap_err().to_string();
    assert!(
        message.starts_with(&format!("{}:1:", path.display())),
        "{message}"
    );
}

#[test]
fn bad_number_is_named_with_its_line() {
    let text = a1_text().replacen("<mass value=\"", "<mass value=\"heavy", 1);
    let line = line_of(&text, "<mass value=\"heavy");
    expect_error(
        "bad_number.urdf",
        &text,
        line,
        &["expected a number", "heavy"],
    );
}
