//! The motion database's binary file format, version 2 (all little-endian):
//! ```text
//! magic "AGMMDB\0\0" | u32 version | f64 frame_time | u32 joints, frames, ranges, clips, rows, feature_dim
//! contact rule: f64 height, f64 speed, u8 swing_when | f64 reference_base_height
//! skeleton: u32 channels | u8 has_root_pos (+3×u32) | 3×f64 root_rest | per joint: str name,
//!           i32 parent, 3×f64 offset, u32 n (+n × (u32 channel index, u8 axis)), u8 has_site (+3×f64)
//! clips: str name each | ranges: 5×u32 (clip, source_start, start, end, mirrored) each
//! zero bytes up to the next multiple of SECTION_ALIGN
//! frames: 3×f32 root position each | 4×f32 (w,x,y,z) per joint per frame | 3×f32 (x, y, yaw) each
//! rows: u32 frame each | 43×f32 raw feature each | 43×f64 mean | 43×f64 std | magic "AGMMEND\0"
//! ```
//! (`str` = u32 byte length + UTF-8.) Loading checks the magic, the version, the feature size, the
//! counts against the file length, index bounds and finiteness, and names what is wrong.
//!
//! The padding puts the bulk sections (every item a multiple of 4 bytes) on 4-byte boundaries of
//! the file, so that a load can use them in place from a memory map of it (see `section`).

use super::bvh::Channel;
use super::database::{FrameRange, MotionDatabase};
use super::features::{ContactRule, SwingWhen, FEATURE_DIM};
use super::section::Section;
use super::skeleton::{Skeleton, SkeletonJoint};
use super::MocapError;
use memmap2::Mmap;
use nalgebra::Vector3;
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

pub const MAGIC: &[u8; 8] = b"AGMMDB\0\0";
pub const END_MAGIC: &[u8; 8] = b"AGMMEND\0";
pub const FORMAT_VERSION: u32 = 2;
/// The file offset the bulk sections start at is a multiple of this (bytes): 4 would do for
/// f32 and u32; 16 starts each quaternion of the first frame on its own 16 bytes.
pub const SECTION_ALIGN: usize = 16;

impl MotionDatabase {
    /// Save to the binary format. The bytes go to a file beside `path` that is then renamed
    /// over it: a process that has the old file mapped (a load) keeps reading the old pages,
    /// where rewriting the file in place would pull them from under it.
    pub fn save(&self, path: &Path) -> Result<(), MocapError> {
        let io = |source| MocapError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut partial = path.as_os_str().to_owned();
        partial.push(format!(".partial-{}", std::process::id()));
        let partial = std::path::PathBuf::from(partial);
        std::fs::write(&partial, self.to_bytes()).map_err(io)?;
        std::fs::rename(&partial, path).map_err(|e| {
            let _ = std::fs::remove_file(&partial);
            io(e)
        })
    }

    /// Load a database written by [`Self::save`]. The file is memory-mapped and its bulk
    /// sections are checked and used in place (see `section`: copying 44 MB into fresh heap
    /// pages was most of a fresh process's load). Where the file cannot be mapped, or on a
    /// big-endian machine, it is decoded as it is read, through one reused block buffer.
    ///
    /// A mapped file must not be truncated while the database lives (its readers would fault):
    /// [`Self::save`] replaces a file by renaming, which leaves existing maps whole.
    pub fn load(path: &Path) -> Result<MotionDatabase, MocapError> {
        let io = |source| MocapError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        // SAFETY: a private read-only map; nothing of ours writes the file while it is mapped
        // (see above), and every byte used is checked as it would be if it had been read.
        let map = match cfg!(target_endian = "little") {
            true => unsafe { Mmap::map(&file) }.ok(),
            false => None,
        };
        match map {
            Some(map) => {
                let len = map.len() as u64;
                Self::read_from(Source::Mapped(Arc::new(map)), len, path)
            }
            None => {
                let len = file.metadata().map_err(io)?.len();
                Self::read_from(Source::Stream(std::io::BufReader::new(file)), len, path)
            }
        }
    }

    /// Parse the binary format from memory (the sections are copied out); `file` names the
    /// source in errors.
    pub fn from_bytes(bytes: &[u8], file: &Path) -> Result<MotionDatabase, MocapError> {
        Self::read_from(Source::Bytes(bytes), bytes.len() as u64, file)
    }

    /// True if the bulk sections are views of a mapped file (a load), false if owned.
    pub fn is_mapped(&self) -> bool {
        self.rotations.is_mapped()
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let nj = self.num_joints();
        let mut w = Vec::with_capacity(
            128 + self.num_frames() * (24 + 16 * nj) + self.features.len() * (4 + 4 * FEATURE_DIM),
        );
        w.extend_from_slice(MAGIC);
        put_u32(&mut w, FORMAT_VERSION);
        put_f64(&mut w, self.frame_time);
        for n in [
            nj,
            self.num_frames(),
            self.ranges.len(),
            self.clip_names.len(),
            self.features.len(),
            FEATURE_DIM,
        ] {
            put_u32(&mut w, n as u32);
        }
        put_f64(&mut w, self.contact_rule.height);
        put_f64(&mut w, self.contact_rule.speed);
        w.push(match self.contact_rule.swing_when {
            SwingWhen::HighOrFast => 0,
            SwingWhen::HighAndFast => 1,
        });
        put_f64(&mut w, self.reference_base_height);
        let sk = &self.skeleton;
        put_u32(&mut w, sk.num_channels as u32);
        match sk.root_position_channels {
            Some(c) => {
                w.push(1);
                c.iter().for_each(|&i| put_u32(&mut w, i as u32));
            }
            None => w.push(0),
        }
        sk.root_rest_position
            .iter()
            .for_each(|&x| put_f64(&mut w, x));
        for j in &sk.joints {
            put_str(&mut w, &j.name);
            w.extend_from_slice(&j.parent.map_or(-1, |p| p as i32).to_le_bytes());
            j.offset.iter().for_each(|&x| put_f64(&mut w, x));
            put_u32(&mut w, j.rotation_channels.len() as u32);
            for &(i, c) in &j.rotation_channels {
                put_u32(&mut w, i as u32);
                w.push(c.axis() as u8);
            }
            match j.end_site {
                Some(s) => {
                    w.push(1);
                    s.iter().for_each(|&x| put_f64(&mut w, x));
                }
                None => w.push(0),
            }
        }
        self.clip_names.iter().for_each(|c| put_str(&mut w, c));
        for r in &self.ranges {
            for x in [r.clip, r.source_start, r.start, r.end, r.mirrored as u32] {
                put_u32(&mut w, x);
            }
        }
        w.resize(w.len().next_multiple_of(SECTION_ALIGN), 0);
        let f32s = |w: &mut Vec<u8>, xs: &[f32]| {
            xs.iter()
                .for_each(|x| w.extend_from_slice(&x.to_le_bytes()))
        };
        self.root_positions.iter().for_each(|p| f32s(&mut w, p));
        self.rotations.iter().for_each(|q| f32s(&mut w, q));
        self.character.iter().for_each(|c| f32s(&mut w, c));
        self.feature_frames.iter().for_each(|&f| put_u32(&mut w, f));
        self.features.iter().for_each(|f| f32s(&mut w, f));
        self.feature_mean.iter().for_each(|&x| put_f64(&mut w, x));
        self.feature_std.iter().for_each(|&x| put_f64(&mut w, x));
        w.extend_from_slice(END_MAGIC);
        w
    }

    /// Parse the binary format from `source` of `len` bytes; `file` names it in errors.
    fn read_from(source: Source, len: u64, file: &Path) -> Result<MotionDatabase, MocapError> {
        let mut r = Reader {
            source,
            len,
            pos: 0,
            file,
            block: Vec::new(),
        };
        let magic_error = || {
            "wrong magic: expected a file written by MotionDatabase::save (starts with \"AGMMDB\")"
                .to_string()
        };
        if len < 8 || r.take::<8>("magic")? != *MAGIC {
            r.pos = 0;
            return Err(r.err(magic_error()));
        }
        let version = r.u32("format version")?;
        if version != FORMAT_VERSION {
            return Err(r.err(format!(
                "format version {version}, expected {FORMAT_VERSION}: rebuild the database from the BVH clips"
            )));
        }
        let frame_time = r.finite("frame time")?;
        let nj = r.u32("joint count")? as usize;
        let nf = r.u32("frame count")? as usize;
        let nr = r.u32("range count")? as usize;
        let nc = r.u32("clip count")? as usize;
        let nrows = r.u32("feature row count")? as usize;
        let dim = r.u32("feature dimension")? as usize;
        if dim != FEATURE_DIM {
            return Err(r.err(format!("feature dimension {dim}, expected {FEATURE_DIM}")));
        }
        if nj == 0 || nf == 0 || nr == 0 || nrows == 0 || frame_time <= 0.0 {
            return Err(r.err(format!("empty database (joints {nj}, frames {nf}, ranges {nr}, rows {nrows}) or bad frame time {frame_time}")));
        }
        // The smallest size of every counted section must fit: reject absurd counts before
        // allocating for them (in u128: counts read from a corrupt file must not overflow the
        // sum). A joint takes at least 37 bytes (empty name, parent, offset, no channel, no
        // site), a clip name 4, a range 20.
        let needed = nf as u128 * (12 + 16 * nj as u128 + 12)
            + SECTION_ALIGN as u128
            + nrows as u128 * (4 + 4 * FEATURE_DIM as u128)
            + nj as u128 * 37
            + nc as u128 * 4
            + nr as u128 * 20;
        if needed > len as u128 {
            return Err(r.err(format!(
                "the counts need at least {needed} bytes, but the file has {len} (truncated?)"
            )));
        }
        let contact_rule = ContactRule {
            height: r.finite("contact height")?,
            speed: r.finite("contact speed")?,
            swing_when: match r.u8("contact rule kind")? {
                0 => SwingWhen::HighOrFast,
                1 => SwingWhen::HighAndFast,
                k => return Err(r.err(format!("unknown contact rule kind {k}"))),
            },
        };
        let reference_base_height = r.finite("reference base height")?;
        let num_channels = r.u32("channel count")? as usize;
        let root_position_channels = match r.u8("root position flag")? {
            0 => None,
            1 => Some([
                r.index("root channel", num_channels)?,
                r.index("root channel", num_channels)?,
                r.index("root channel", num_channels)?,
            ]),
            k => return Err(r.err(format!("bad root position flag {k}"))),
        };
        let root_rest_position = r.vec3("root rest position")?;
        let mut joints = Vec::with_capacity(nj);
        for j in 0..nj {
            let name = r.string("joint name")?;
            let parent = i32::from_le_bytes(r.take::<4>("joint parent")?);
            let parent = match parent {
                -1 if j == 0 => None,
                p if p >= 0 && (p as usize) < j => Some(p as usize),
                p => return Err(r.err(format!("joint {j} has bad parent {p}"))),
            };
            let offset = r.vec3("joint offset")?;
            let n = r.u32("rotation channel count")? as usize;
            if n > 3 {
                return Err(r.err(format!("joint '{name}' has {n} rotation channels")));
            }
            let mut rotation_channels = Vec::with_capacity(n);
            for _ in 0..n {
                let i = r.index("rotation channel", num_channels)?;
                let c = match r.u8("rotation axis")? {
                    0 => Channel::Xrotation,
                    1 => Channel::Yrotation,
                    2 => Channel::Zrotation,
                    a => return Err(r.err(format!("bad rotation axis {a}"))),
                };
                rotation_channels.push((i, c));
            }
            let end_site = match r.u8("end site flag")? {
                0 => None,
                1 => Some(r.vec3("end site")?),
                k => return Err(r.err(format!("bad end site flag {k}"))),
            };
            joints.push(SkeletonJoint {
                name,
                parent,
                offset,
                rotation_channels,
                end_site,
            });
        }
        let skeleton = Skeleton::new(
            joints,
            root_position_channels,
            root_rest_position,
            num_channels,
            file,
        )?;
        let mut clip_names = Vec::with_capacity(nc);
        for _ in 0..nc {
            clip_names.push(r.string("clip name")?);
        }
        let mut ranges = Vec::with_capacity(nr);
        let mut expect_start = 0u32;
        for _ in 0..nr {
            let fr = FrameRange {
                clip: r.u32("range clip")?,
                source_start: r.u32("range source start")?,
                start: r.u32("range start")?,
                end: r.u32("range end")?,
                mirrored: match r.u32("range mirrored flag")? {
                    0 => false,
                    1 => true,
                    k => return Err(r.err(format!("bad mirrored flag {k}"))),
                },
            };
            if fr.clip as usize >= nc || fr.start != expect_start || fr.end <= fr.start {
                return Err(r.err(format!("bad frame range {fr:?}")));
            }
            expect_start = fr.end;
            ranges.push(fr);
        }
        if expect_start as usize != nf {
            return Err(r.err(format!("ranges cover {expect_start} frames, expected {nf}")));
        }
        let mut padding = [0u8; SECTION_ALIGN];
        let pad = (r.pos as usize).next_multiple_of(SECTION_ALIGN) - r.pos as usize;
        r.fill(&mut padding[..pad], "section padding")?;
        if padding.iter().any(|&b| b != 0) {
            return Err(r.err("section padding is not zero (corrupt file)".into()));
        }
        let root_positions = r.f32_arrays(nf, |k| format!("root position {k}"), "", |_| true)?;
        let rotations = r.f32_arrays(
            nf * nj,
            |k| format!("rotation {k} (frame {}, joint {})", k / nj, k % nj),
            "a unit quaternion",
            |q| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0).abs() <= 1e-3,
        )?;
        let character = r.f32_arrays(nf, |k| format!("character frame {k}"), "", |_| true)?;
        let feature_frames = r.u32s(nrows, nf, "feature frame")?;
        let features = r.f32_arrays(nrows, |k| format!("feature row {k}"), "", |_| true)?;
        let mut feature_mean = [0.0; FEATURE_DIM];
        let mut feature_std = [0.0; FEATURE_DIM];
        for m in feature_mean.iter_mut() {
            *m = r.finite("feature mean")?;
        }
        for s in feature_std.iter_mut() {
            *s = r.finite("feature std")?;
        }
        if r.take::<8>("end marker")? != *END_MAGIC {
            return Err(r.err("missing end marker (corrupt or truncated file)".into()));
        }
        if !r.at_end() {
            return Err(r.err(format!(
                "{} unexpected bytes after the end marker",
                len.saturating_sub(r.pos).max(1)
            )));
        }
        Ok(MotionDatabase {
            skeleton,
            frame_time,
            contact_rule,
            clip_names,
            ranges,
            root_positions,
            rotations,
            character,
            feature_frames,
            features,
            feature_mean,
            feature_std,
            reference_base_height,
        })
    }
}

fn put_u32(w: &mut Vec<u8>, x: u32) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_f64(w: &mut Vec<u8>, x: f64) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u32(w, s.len() as u32);
    w.extend_from_slice(s.as_bytes());
}

/// Bytes decoded per block of a bulk section read from a stream.
const BLOCK_BYTES: usize = 1 << 16;

/// Where the bytes come from.
enum Source<'a> {
    /// A file decoded as it is read.
    Stream(std::io::BufReader<std::fs::File>),
    /// Bytes in memory; the bulk sections are copied out.
    Bytes(&'a [u8]),
    /// A mapped file; the bulk sections are used in place.
    Mapped(Arc<Mmap>),
}

/// A sequential reader of `len` bytes from `source`; `pos` is the offset of the next byte.
struct Reader<'a> {
    source: Source<'a>,
    len: u64,
    pos: u64,
    file: &'a Path,
    /// The reused buffer of the bulk sections read from a stream.
    block: Vec<u8>,
}

/// An item of a bulk section: plain data, decoded from its little-endian bytes.
trait LittleEndianItem: bytemuck::Pod {
    fn from_le(bytes: &[u8]) -> Self;
}

impl LittleEndianItem for u32 {
    fn from_le(b: &[u8]) -> u32 {
        u32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }
}

impl<const N: usize> LittleEndianItem for [f32; N] {
    fn from_le(bytes: &[u8]) -> [f32; N] {
        let mut a = [0f32; N];
        for (x, b) in a.iter_mut().zip(bytes.chunks_exact(4)) {
            *x = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        a
    }
}

impl Reader<'_> {
    fn err(&self, message: String) -> MocapError {
        MocapError::Database {
            file: self.file.to_path_buf(),
            message: format!("at byte {}: {message}", self.pos),
        }
    }
    fn truncated(&self, what: &str) -> MocapError {
        self.err(format!("file ends early: expected {what} (truncated?)"))
    }
    /// Fill `buf` from the source; an early end (or a read error) is a truncated file.
    fn fill(&mut self, buf: &mut [u8], what: &str) -> Result<(), MocapError> {
        if buf.len() as u64 > self.len - self.pos {
            return Err(self.truncated(what));
        }
        let at = self.pos as usize;
        let read = match &mut self.source {
            Source::Stream(s) => s.read_exact(buf),
            Source::Bytes(b) => {
                buf.copy_from_slice(&b[at..at + buf.len()]);
                Ok(())
            }
            Source::Mapped(m) => {
                buf.copy_from_slice(&m[at..at + buf.len()]);
                Ok(())
            }
        };
        match read {
            Ok(()) => {
                self.pos += buf.len() as u64;
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => Err(self.truncated(what)),
            Err(e) => Err(self.err(format!("cannot read {what}: {e}"))),
        }
    }
    /// True if every byte has been read (a stream is asked for one more).
    fn at_end(&mut self) -> bool {
        let rest = match &mut self.source {
            Source::Stream(s) => s.read(&mut [0u8; 1]).map_or(true, |n| n > 0),
            Source::Bytes(_) | Source::Mapped(_) => false,
        };
        self.pos == self.len && !rest
    }
    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], MocapError> {
        let mut b = [0u8; N];
        self.fill(&mut b, what)?;
        Ok(b)
    }
    fn u8(&mut self, what: &str) -> Result<u8, MocapError> {
        Ok(self.take::<1>(what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, MocapError> {
        Ok(u32::from_le_bytes(self.take(what)?))
    }
    fn index(&mut self, what: &str, bound: usize) -> Result<usize, MocapError> {
        let i = self.u32(what)? as usize;
        if i >= bound {
            return Err(self.err(format!("{what} {i} out of range (< {bound} expected)")));
        }
        Ok(i)
    }
    fn finite(&mut self, what: &str) -> Result<f64, MocapError> {
        let x = f64::from_le_bytes(self.take(what)?);
        if !x.is_finite() {
            return Err(self.err(format!("{what} is not finite")));
        }
        Ok(x)
    }
    fn vec3(&mut self, what: &str) -> Result<Vector3<f64>, MocapError> {
        Ok(Vector3::new(
            self.finite(what)?,
            self.finite(what)?,
            self.finite(what)?,
        ))
    }
    fn string(&mut self, what: &str) -> Result<String, MocapError> {
        let n = self.u32(what)? as usize;
        if n > 4096 || n as u64 > self.len - self.pos {
            return Err(self.err(format!("bad {what} length {n}")));
        }
        let mut b = vec![0u8; n];
        self.fill(&mut b, what)?;
        String::from_utf8(b).map_err(|_| self.err(format!("{what} is not UTF-8")))
    }
    /// A bulk section of `count` items (the first named `what` in errors), each checked by
    /// `problem` (item, index: what is wrong with it, if anything). From a mapped file whose
    /// bytes are aligned for `T`, the section is a view of the map; otherwise the items are
    /// decoded block by block into an owned section.
    fn bulk<T: LittleEndianItem>(
        &mut self,
        count: usize,
        what: &str,
        problem: impl Fn(&T, usize) -> Option<String>,
    ) -> Result<Section<T>, MocapError> {
        let size = std::mem::size_of::<T>();
        let fits = count
            .checked_mul(size)
            .is_some_and(|n| n as u64 <= self.len - self.pos);
        if !fits {
            return Err(self.truncated(&format!("{count} × {what}")));
        }
        let at = self.pos as usize;
        let view = match &self.source {
            Source::Mapped(map) => Section::<T>::mapped(map, at, count),
            Source::Stream(_) | Source::Bytes(_) => None,
        };
        if let Some(section) = view {
            let bad = section
                .iter()
                .enumerate()
                .find_map(|(i, x)| Some((i, problem(x, i)?)));
            if let Some((i, message)) = bad {
                self.pos = (at + i * size) as u64;
                return Err(self.err(message));
            }
            self.pos += (count * size) as u64;
            return Ok(section);
        }
        let per_block = (BLOCK_BYTES / size).max(1);
        let mut block = std::mem::take(&mut self.block);
        let mut out: Vec<T> = Vec::with_capacity(count);
        let mut k = 0;
        let mut result = Ok(());
        while k < count && result.is_ok() {
            let n = per_block.min(count - k);
            block.resize(n * size, 0);
            let block_at = self.pos;
            result = self.fill(&mut block, what);
            if result.is_ok() {
                for (i, chunk) in block.chunks_exact(size).enumerate() {
                    let x = T::from_le(chunk);
                    if let Some(message) = problem(&x, k + i) {
                        self.pos = block_at + (i * size) as u64;
                        result = Err(self.err(message));
                        break;
                    }
                    out.push(x);
                }
            }
            k += n;
        }
        self.block = block;
        result.map(|()| out.into())
    }
    /// `count` arrays of N f32 (item k named `name(k)` in errors), each finite and `valid` (a
    /// rule the error states as `rule`).
    fn f32_arrays<const N: usize>(
        &mut self,
        count: usize,
        name: impl Fn(usize) -> String,
        rule: &str,
        valid: impl Fn(&[f32; N]) -> bool,
    ) -> Result<Section<[f32; N]>, MocapError> {
        self.bulk(count, &name(0), |a: &[f32; N], k| {
            let finite = a.iter().all(|x| x.is_finite());
            match finite && valid(a) {
                true => None,
                false => {
                    let problem = if finite { rule } else { "finite" };
                    Some(format!("{} is not {problem}: {a:?}", name(k)))
                }
            }
        })
    }
    /// `count` u32, each below `bound`.
    fn u32s(&mut self, count: usize, bound: usize, what: &str) -> Result<Section<u32>, MocapError> {
        self.bulk(count, what, |&x: &u32, _| {
            (x as usize >= bound).then(|| format!("{what} {x} out of range (< {bound} expected)"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::DatabaseOptions;
    use std::sync::OnceLock;

    /// The product's data/ database and its bytes (built once).
    fn saved() -> &'static (MotionDatabase, Vec<u8>) {
        static DB: OnceLock<(MotionDatabase, Vec<u8>)> = OnceLock::new();
        DB.get_or_init(|| {
            let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
            let (db, _) = MotionDatabase::build(&data, None, &DatabaseOptions::default()).unwrap();
            let bytes = db.to_bytes();
            (db, bytes)
        })
    }

    /// Byte offsets of the rotations, the feature frames and the features (the layout above).
    fn offsets(db: &MotionDatabase, len: usize) -> (usize, usize, usize) {
        let (nf, nj, rows) = (db.num_frames(), db.num_joints(), db.features.len());
        let features = len - 8 - 2 * 8 * FEATURE_DIM - rows * 4 * FEATURE_DIM;
        let frames = features - rows * 4;
        let rotations = frames - nf * 12 - nf * nj * 16;
        (rotations, frames, features)
    }

    /// A scratch file under target/ (unit tests have no CARGO_TARGET_TMPDIR).
    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/mocap_format_tests");
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(format!("{}-{name}", std::process::id()))
    }

    /// The error of decoding `bytes` from memory, checked to be the same as that of loading
    /// them from a file (the mapped path).
    fn error(bytes: &[u8]) -> String {
        // (Not `expect_err`: it would print the whole database.)
        let Err(e) = MotionDatabase::from_bytes(bytes, Path::new("bad.agdb")) else {
            panic!("a corrupt database decodes");
        };
        assert!(matches!(e, MocapError::Database { .. }), "{e}");
        let s = e.to_string();
        assert!(s.starts_with("bad.agdb: "), "{s}");
        let file = scratch("bad.agdb");
        std::fs::write(&file, bytes).unwrap();
        let Err(loaded) = MotionDatabase::load(&file) else {
            panic!("a corrupt database loads");
        };
        let loaded = loaded.to_string();
        std::fs::remove_file(&file).unwrap();
        assert_eq!(
            loaded.strip_prefix(&format!("{}: ", file.display())),
            s.strip_prefix("bad.agdb: ")
        );
        s
    }

    #[test]
    fn round_trip_is_exact() {
        let (db, bytes) = saved();
        let back = MotionDatabase::from_bytes(bytes, Path::new("x")).unwrap();
        assert!(!back.is_mapped());
        assert_eq!(&back, db);
        let file = scratch("round_trip.agdb");
        db.save(&file).unwrap();
        let mapped = MotionDatabase::load(&file).unwrap();
        assert!(mapped.is_mapped());
        assert_eq!(&mapped, db);
        // Saving over a mapped file leaves the loaded database whole (saves rename).
        let mut other = db.clone();
        other.features.to_mut()[0][0] += 1.0;
        other.save(&file).unwrap();
        assert_eq!(&mapped, db);
        assert_eq!(&MotionDatabase::load(&file).unwrap(), &other);
        std::fs::remove_file(&file).unwrap();
    }

    #[test]
    fn corrupt_sections_are_named_with_their_position() {
        let (db, bytes) = saved();
        let (rotations, frames, features) = offsets(db, bytes.len());
        let nj = db.num_joints();

        let mut v = bytes.clone();
        let k = 5 * FEATURE_DIM + 7;
        v[features + 4 * k..features + 4 * k + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let s = error(&v);
        assert!(s.contains("feature row 5 is not finite"), "{s}");
        assert!(
            s.contains(&format!("at byte {}", features + 4 * 5 * FEATURE_DIM)),
            "{s}"
        );

        let mut v = bytes.clone();
        let k = 3 * nj + 2; // frame 3, joint 2: its w scaled to 2
        v[rotations + 16 * k..rotations + 16 * k + 4].copy_from_slice(&2f32.to_le_bytes());
        let s = error(&v);
        assert!(
            s.contains("(frame 3, joint 2) is not a unit quaternion"),
            "{s}"
        );

        let mut v = bytes.clone();
        let nf = db.num_frames() as u32;
        v[frames + 8..frames + 12].copy_from_slice(&nf.to_le_bytes());
        let s = error(&v);
        assert!(
            s.contains(&format!("feature frame {nf} out of range")),
            "{s}"
        );

        let mut v = bytes.clone();
        // The last byte before the bulk sections: padding, or a range's mirrored flag.
        v[rotations - 12 * db.num_frames() - 1] = 1;
        let s = error(&v);
        assert!(
            s.contains("section padding is not zero") || s.contains("mirrored flag"),
            "{s}"
        );

        // Absurd counts are rejected before anything is allocated for them.
        // (Joint, frame, range, clip, row counts: after the magic, the version, the frame time.)
        for at in [20, 24, 28, 32, 36] {
            let mut v = bytes.clone();
            v[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            error(&v);
        }
    }
}
