//! A BVH (Biovision hierarchy) reader.
//!
//! Written for this project instead of taking a crate: it must keep line numbers for its errors
//! (file, line, what was expected), read the channel order of every joint from the file, tolerate
//! CRLF line endings, keep End Sites (the feet are End Sites) and report a truncated motion
//! section instead of silently padding it. The values are kept exactly as written (centimetres and
//! degrees in the MANN clips); units and axes are converted in [`super::skeleton`].
//!
//! Accepted grammar (whitespace-separated tokens, any line ending):
//! ```text
//! HIERARCHY
//! ROOT <name> { OFFSET x y z  CHANNELS n <channel>...  (JOINT <name> {...} | End Site { OFFSET x y z })* }
//! MOTION
//! Frames: <n>
//! Frame Time: <seconds>
//! <n lines of as many numbers as there are channels>
//! ```

use std::path::{Path, PathBuf};

/// One animation channel, in the order the file lists it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    fn parse(token: &str) -> Option<Channel> {
        Some(match token {
            "Xposition" => Channel::Xposition,
            "Yposition" => Channel::Yposition,
            "Zposition" => Channel::Zposition,
            "Xrotation" => Channel::Xrotation,
            "Yrotation" => Channel::Yrotation,
            "Zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }
    /// Axis index 0, 1, 2 for X, Y, Z.
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }
}

/// One joint of the hierarchy, values as in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    pub name: String,
    /// Index of the parent joint; joints are stored parents first (file order).
    pub parent: Option<usize>,
    /// OFFSET as written (file units).
    pub offset: [f64; 3],
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel within a motion row.
    pub first_channel: usize,
    /// OFFSET of this joint's End Site, if it has one (file units).
    pub end_site: Option<[f64; 3]>,
    /// Line of the joint's name in the file (for later error messages).
    pub line: usize,
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Where it was read from (used in error messages).
    pub file: PathBuf,
    pub joints: Vec<BvhJoint>,
    /// Channels per motion row.
    pub num_channels: usize,
    pub num_frames: usize,
    /// Seconds per frame.
    pub frame_time: f64,
    /// `num_frames × num_channels` values, row-major, as written.
    pub motion: Vec<f64>,
}

impl Bvh {
    /// The motion row of frame `i`.
    pub fn frame(&self, i: usize) -> &[f64] {
        &self.motion[i * self.num_channels..(i + 1) * self.num_channels]
    }
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

/// Why a BVH file could not be read. Every parse error names the file, the 1-based line and what
/// was expected there.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    #[error("{}: cannot read BVH file: {source}", file.display())]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: expected {expected}, found {found}", file.display())]
    Syntax {
        file: PathBuf,
        line: usize,
        expected: String,
        found: String,
    },
    #[error("{}:{line}: {message}", file.display())]
    Invalid {
        file: PathBuf,
        line: usize,
        message: String,
    },
}

/// Read and parse a BVH file.
pub fn read_bvh(path: &Path) -> Result<Bvh, BvhError> {
    let text = std::fs::read_to_string(path).map_err(|source| BvhError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_bvh(&text, path)
}

/// Tokens of the hierarchy part with their line numbers.
struct Tokens<'a> {
    file: &'a Path,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'a>>>,
    current: std::str::SplitAsciiWhitespace<'a>,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, file: &'a Path) -> Self {
        Tokens {
            file,
            lines: text.lines().enumerate().peekable(),
            current: "".split_ascii_whitespace(),
            line: 0,
        }
    }

    /// Next token, moving to following lines as needed; None at the end of the file.
    fn next(&mut self) -> Option<&'a str> {
        loop {
            if let Some(t) = self.current.next() {
                return Some(t);
            }
            let (i, l) = self.lines.next()?;
            self.line = i + 1;
            self.current = l.split_ascii_whitespace();
        }
    }

    /// The rest of the file as (line number, line), starting at the line after the current one.
    /// Only valid when the current line has no tokens left.
    fn remaining_lines(self) -> impl Iterator<Item = (usize, &'a str)> {
        self.lines.map(|(i, l)| (i + 1, l))
    }

    fn syntax(&self, expected: &str, found: Option<&str>) -> BvhError {
        BvhError::Syntax {
            file: self.file.to_path_buf(),
            line: self.line.max(1),
            expected: expected.to_string(),
            found: match found {
                Some(t) => format!("'{t}'"),
                None => "end of file".to_string(),
            },
        }
    }

    fn expect(&mut self, keyword: &str) -> Result<(), BvhError> {
        match self.next() {
            Some(t) if t == keyword => Ok(()),
            other => Err(self.syntax(&format!("'{keyword}'"), other)),
        }
    }

    fn number<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, BvhError> {
        let t = self.next();
        t.and_then(|t| t.parse::<T>().ok())
            .ok_or_else(|| self.syntax(what, t))
    }

    fn finite(&mut self, what: &str) -> Result<f64, BvhError> {
        let t = self.next();
        t.and_then(|t| t.parse::<f64>().ok())
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.syntax(what, t))
    }

    fn offset(&mut self) -> Result<[f64; 3], BvhError> {
        self.expect("OFFSET")?;
        Ok([
            self.finite("the OFFSET x value (a number)")?,
            self.finite("the OFFSET y value (a number)")?,
            self.finite("the OFFSET z value (a number)")?,
        ])
    }
}

/// Parse the text of a BVH file; `file` is used in error messages only.
pub fn parse_bvh(text: &str, file: &Path) -> Result<Bvh, BvhError> {
    let mut tok = Tokens::new(text, file);
    tok.expect("HIERARCHY")?;
    tok.expect("ROOT")?;
    let mut joints: Vec<BvhJoint> = Vec::new();
    let mut num_channels = 0usize;
    parse_joint(&mut tok, None, &mut joints, &mut num_channels)?;
    match tok.next() {
        Some("MOTION") => {}
        other => return Err(tok.syntax("'MOTION' (a BVH file has a single ROOT hierarchy)", other)),
    }
    tok.expect("Frames:")?;
    let num_frames: usize = tok.number("the number of frames (a non-negative integer)")?;
    let frames_line = tok.line;
    tok.expect("Frame")?;
    tok.expect("Time:")?;
    let frame_time = tok.finite("the frame time in seconds (a number)")?;
    if frame_time <= 0.0 {
        return Err(BvhError::Invalid {
            file: file.to_path_buf(),
            line: tok.line,
            message: format!("expected a positive Frame Time, found {frame_time}"),
        });
    }
    if tok.current.clone().next().is_some() {
        let found = tok.current.clone().next();
        return Err(tok.syntax("the end of the 'Frame Time:' line", found));
    }
    let header_line = tok.line;
    let mut motion = Vec::with_capacity(num_frames * num_channels);
    let mut rows = 0usize;
    let mut last_line = header_line;
    for (line_no, line) in tok.remaining_lines() {
        last_line = line_no;
        let mut n = 0usize;
        let mut values = line.split_ascii_whitespace().peekable();
        if values.peek().is_none() {
            continue; // blank line
        }
        if rows == num_frames {
            return Err(BvhError::Syntax {
                file: file.to_path_buf(),
                line: line_no,
                expected: format!(
                    "the end of the file after the {num_frames} frames declared by 'Frames:'"
                ),
                found: "another motion row".into(),
            });
        }
        for v in values {
            let x = v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| BvhError::Syntax {
                    file: file.to_path_buf(),
                    line: line_no,
                    expected: format!("a number (channel {} of frame {})", n + 1, rows + 1),
                    found: format!("'{v}'"),
                })?;
            if n < num_channels {
                motion.push(x);
            }
            n += 1;
        }
        if n != num_channels {
            return Err(BvhError::Syntax {
                file: file.to_path_buf(),
                line: line_no,
                expected: format!(
                    "{num_channels} values in motion row {} (one per channel)",
                    rows + 1
                ),
                found: format!("{n} values"),
            });
        }
        rows += 1;
    }
    if rows != num_frames {
        return Err(BvhError::Syntax {
            file: file.to_path_buf(),
            line: last_line,
            expected: format!(
                "{num_frames} motion rows (declared by 'Frames:' on line {frames_line})"
            ),
            found: format!("end of file after {rows} rows (truncated file?)"),
        });
    }
    Ok(Bvh {
        file: file.to_path_buf(),
        joints,
        num_channels,
        num_frames,
        frame_time,
        motion,
    })
}

fn parse_joint(
    tok: &mut Tokens,
    parent: Option<usize>,
    joints: &mut Vec<BvhJoint>,
    num_channels: &mut usize,
) -> Result<(), BvhError> {
    let name = match tok.next() {
        Some("{") | None => return Err(tok.syntax("a joint name", Some("{"))),
        Some(n) => n.to_string(),
    };
    let line = tok.line;
    if joints.iter().any(|j| j.name == name) {
        return Err(BvhError::Invalid {
            file: tok.file.to_path_buf(),
            line,
            message: format!("joint name '{name}' is used twice"),
        });
    }
    tok.expect("{")?;
    let offset = tok.offset()?;
    tok.expect("CHANNELS")?;
    let n: usize = tok.number("the number of channels (0 to 6)")?;
    if n > 6 {
        return Err(BvhError::Invalid {
            file: tok.file.to_path_buf(),
            line: tok.line,
            message: format!("expected at most 6 channels for joint '{name}', found {n}"),
        });
    }
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let t = tok.next();
        let c = t.and_then(Channel::parse).ok_or_else(|| {
            tok.syntax(
                "a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation)",
                t,
            )
        })?;
        if channels.contains(&c) {
            return Err(BvhError::Invalid {
                file: tok.file.to_path_buf(),
                line: tok.line,
                message: format!("channel {c:?} listed twice for joint '{name}'"),
            });
        }
        channels.push(c);
    }
    let index = joints.len();
    joints.push(BvhJoint {
        name,
        parent,
        offset,
        channels,
        first_channel: *num_channels,
        end_site: None,
        line,
    });
    *num_channels += n;
    loop {
        match tok.next() {
            Some("JOINT") => parse_joint(tok, Some(index), joints, num_channels)?,
            Some("End") => {
                tok.expect("Site")?;
                tok.expect("{")?;
                let site = tok.offset()?;
                tok.expect("}")?;
                if joints[index].end_site.is_some() {
                    return Err(BvhError::Invalid {
                        file: tok.file.to_path_buf(),
                        line: tok.line,
                        message: format!(
                            "joint '{}' has more than one End Site",
                            joints[index].name
                        ),
                    });
                }
                joints[index].end_site = Some(site);
            }
            Some("}") => return Ok(()),
            other => {
                let expected = format!(
                    "'JOINT', 'End Site' or '}}' closing joint '{}'",
                    joints[index].name
                );
                return Err(tok.syntax(&expected, other));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: &str = "HIERARCHY\r\nROOT Hips\r\n{\r\n  OFFSET 1 2 3\r\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n  JOINT Leg\r\n  {\r\n    OFFSET 0 -10 0\r\n    CHANNELS 3 Zrotation Xrotation Yrotation\r\n    End Site\r\n    {\r\n      OFFSET 0 -5 0\r\n    }\r\n  }\r\n}\r\nMOTION\r\nFrames:\t2\r\nFrame Time:\t0.0166667\r\n1 2 3 4 5 6 7 8 9 \r\n10 11 12 13 14 15 16 17 18 \r\n";

    #[test]
    fn parses_crlf_file() {
        let b = parse_bvh(TINY, Path::new("tiny.bvh")).unwrap();
        assert_eq!(b.joints.len(), 2);
        assert_eq!(b.num_channels, 9);
        assert_eq!(b.num_frames, 2);
        assert_eq!(b.joints[1].parent, Some(0));
        assert_eq!(b.joints[1].first_channel, 6);
        assert_eq!(b.joints[1].end_site, Some([0.0, -5.0, 0.0]));
        assert_eq!(
            b.joints[0].channels[3..],
            [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
        );
        assert_eq!(b.frame(1)[8], 18.0);
        assert!((b.frame_time - 0.0166667).abs() < 1e-12);
    }

    #[test]
    fn short_row_names_line() {
        let text = TINY.replace("10 11 12 13 14 15 16 17 18", "10 11 12");
        let e = parse_bvh(&text, Path::new("t.bvh"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.bvh:20") && e.contains("9 values"), "{e}");
    }

    #[test]
    fn bad_channel_names_line() {
        let text = TINY.replace(
            "Zrotation Xrotation Yrotation\r\n    End",
            "Zrotation Wrotation Yrotation\r\n    End",
        );
        let e = parse_bvh(&text, Path::new("t.bvh"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.bvh:9") && e.contains("'Wrotation'"), "{e}");
    }
}
