//! The controller's run-time state as bytes (behind fmi2SerializeFMUstate and
//! fmi2DeSerializeFMUstate).
//!
//! Only what changes while the controller runs is written. A state is restored **in place** into
//! a controller built from the same settings (robot model, configuration, motion database, solver
//! structures), which overwrites its dynamic state; the restored controller then continues bit for
//! bit as the saved one would have. Every f64 is written as its bit pattern, little-endian.
//!
//! Each struct lists its fields next to its definition with [`snapshot_fields!`]: the saved ones,
//! then, after `skip:`, the ones that are not state (settings, data rebuilt from them, scratch that
//! is written before it is read), each group with a comment saying why. The list must name every
//! field (the macro destructures the struct without `..`), so a new field does not compile until
//! it is classified.
//!
//! A blob: magic bytes, [`SNAPSHOT_FORMAT_VERSION`] (u32), total length (u64), the payload, and an
//! FNV-1a 64 checksum (u64) of everything before it. A blob that is truncated, corrupted, of
//! another version or made for another robot or gait is refused with a [`SnapshotError`], never
//! with a panic.

use nalgebra::{Quaternion, SMatrix, UnitQuaternion};

/// Version of the byte layout; bump it whenever the payload of any type changes.
pub const SNAPSHOT_FORMAT_VERSION: u32 = 6;

/// The first bytes of every blob.
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"AGAITSST";

/// Magic, version and total length.
const HEADER_LEN: usize = 8 + 4 + 8;
const CHECKSUM_LEN: usize = 8;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    #[error(
        "controller state is truncated: {needed} bytes needed at offset {offset}, {available} left"
    )]
    Truncated {
        offset: usize,
        needed: usize,
        available: usize,
    },
    #[error("not an Animal Gaits controller state (the magic bytes are wrong)")]
    BadMagic,
    #[error("controller state has format version {found}; this build reads version {expected}")]
    Version { found: u32, expected: u32 },
    #[error("controller state declares {declared} bytes but {actual} were given")]
    Length { declared: u64, actual: usize },
    #[error("controller state is corrupted: checksum {stored:#018x}, computed {computed:#018x}")]
    Checksum { stored: u64, computed: u64 },
    #[error("controller state was saved for {what} {saved}; this controller has {current}")]
    Mismatch {
        what: &'static str,
        saved: String,
        current: String,
    },
    #[error("controller state holds an invalid {what}: {value}")]
    Invalid { what: &'static str, value: u64 },
    #[error("controller state has {extra} bytes after its last field")]
    TrailingBytes { extra: usize },
}

/// Little-endian reads from a byte slice; running out is [`SnapshotError::Truncated`].
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, position: 0 }
    }
    pub fn position(&self) -> usize {
        self.position
    }
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.position
    }
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], SnapshotError> {
        if n > self.remaining() {
            return Err(SnapshotError::Truncated {
                offset: self.position,
                needed: n,
                available: self.remaining(),
            });
        }
        let s = &self.bytes[self.position..self.position + n];
        self.position += n;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], SnapshotError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    pub fn u8(&mut self) -> Result<u8, SnapshotError> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Result<u32, SnapshotError> {
        self.array().map(u32::from_le_bytes)
    }
    pub fn u64(&mut self) -> Result<u64, SnapshotError> {
        self.array().map(u64::from_le_bytes)
    }
    /// A length prefix (u64) of a sequence of elements of at least one byte each: one longer than
    /// the bytes left is refused before anything is allocated for it.
    pub fn length_prefix(&mut self) -> Result<usize, SnapshotError> {
        let offset = self.position;
        let n = self.u64()?;
        match usize::try_from(n) {
            Ok(n) if n <= self.remaining() => Ok(n),
            _ => Err(SnapshotError::Truncated {
                offset,
                needed: usize::try_from(n).unwrap_or(usize::MAX),
                available: self.remaining(),
            }),
        }
    }
    /// A string written by [`write_str`].
    pub fn str(&mut self) -> Result<&'a str, SnapshotError> {
        let n = self.length_prefix()?;
        let offset = self.position;
        std::str::from_utf8(self.take(n)?).map_err(|_| SnapshotError::Invalid {
            what: "string (not UTF-8) at offset",
            value: offset as u64,
        })
    }
    /// Err unless every byte has been read.
    pub fn finish(&self) -> Result<(), SnapshotError> {
        match self.remaining() {
            0 => Ok(()),
            extra => Err(SnapshotError::TrailingBytes { extra }),
        }
    }
}

pub fn write_str(out: &mut Vec<u8>, s: &str) {
    (s.len() as u64).save(out);
    out.extend_from_slice(s.as_bytes());
}

/// Save and in-place restore of run-time state.
pub trait Snapshot {
    fn save(&self, out: &mut Vec<u8>);
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError>;
}

/// `impl Snapshot` for a struct by its fields, in order:
/// `snapshot_fields!(Type { saved_a, saved_b; skip: static_c, scratch_d });`.
/// Every field must be named once (saved or skipped); the `skip:` part may be left out.
macro_rules! snapshot_fields {
    ($ty:ident { $($field:ident),* $(,)? $(; skip: $($skip:ident),* $(,)?)? }) => {
        impl $crate::snapshot::Snapshot for $ty {
            fn save(&self, out: &mut Vec<u8>) {
                let $ty { $($field,)* $($($skip: _,)*)? } = self;
                $($crate::snapshot::Snapshot::save($field, out);)*
            }
            fn restore(
                &mut self,
                input: &mut $crate::snapshot::Reader<'_>,
            ) -> Result<(), $crate::snapshot::SnapshotError> {
                let $ty { $($field,)* $($($skip: _,)*)? } = self;
                $($crate::snapshot::Snapshot::restore($field, input)?;)*
                Ok(())
            }
        }
    };
}
pub(crate) use snapshot_fields;

impl Snapshot for f64 {
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_bits().to_le_bytes());
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = f64::from_bits(input.u64()?);
        Ok(())
    }
}

impl Snapshot for f32 {
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_bits().to_le_bytes());
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = f32::from_bits(input.u32()?);
        Ok(())
    }
}

impl Snapshot for bool {
    fn save(&self, out: &mut Vec<u8>) {
        out.push(u8::from(*self));
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = match input.u8()? {
            0 => false,
            1 => true,
            v => {
                return Err(SnapshotError::Invalid {
                    what: "bool",
                    value: v.into(),
                })
            }
        };
        Ok(())
    }
}

impl Snapshot for u8 {
    fn save(&self, out: &mut Vec<u8>) {
        out.push(*self);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = input.u8()?;
        Ok(())
    }
}

impl Snapshot for u32 {
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = input.u32()?;
        Ok(())
    }
}

impl Snapshot for u64 {
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = input.u64()?;
        Ok(())
    }
}

impl Snapshot for i64 {
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        *self = input.u64()? as i64;
        Ok(())
    }
}

/// As a u64, so a blob does not depend on the platform's pointer width.
impl Snapshot for usize {
    fn save(&self, out: &mut Vec<u8>) {
        (*self as u64).save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let v = input.u64()?;
        *self = usize::try_from(v).map_err(|_| SnapshotError::Invalid {
            what: "usize",
            value: v,
        })?;
        Ok(())
    }
}

impl<T: Snapshot, const N: usize> Snapshot for [T; N] {
    fn save(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|x| x.save(out));
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        self.iter_mut().try_for_each(|x| x.restore(input))
    }
}

/// Length prefix, then the elements; restore resizes to the saved length.
impl<T: Snapshot + Default + Clone> Snapshot for Vec<T> {
    fn save(&self, out: &mut Vec<u8>) {
        self.len().save(out);
        self.iter().for_each(|x| x.save(out));
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let n = input.length_prefix()?;
        self.resize(n, T::default());
        self.iter_mut().try_for_each(|x| x.restore(input))
    }
}

/// A tag byte (0 = None, 1 = Some), then the value.
impl<T: Snapshot + Default> Snapshot for Option<T> {
    fn save(&self, out: &mut Vec<u8>) {
        self.is_some().save(out);
        if let Some(x) = self {
            x.save(out);
        }
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let mut some = false;
        some.restore(input)?;
        if some {
            self.get_or_insert_with(T::default).restore(input)
        } else {
            *self = None;
            Ok(())
        }
    }
}

impl<A: Snapshot, B: Snapshot> Snapshot for (A, B) {
    fn save(&self, out: &mut Vec<u8>) {
        self.0.save(out);
        self.1.save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        self.0.restore(input)?;
        self.1.restore(input)
    }
}

/// Every element, column-major (vectors and matrices of fixed size).
impl<const R: usize, const C: usize> Snapshot for SMatrix<f64, R, C> {
    fn save(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|x| x.save(out));
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        self.iter_mut().try_for_each(|x| x.restore(input))
    }
}

/// The four coordinates as stored (x, y, z, w), not renormalized, so the bits come back.
impl Snapshot for UnitQuaternion<f64> {
    fn save(&self, out: &mut Vec<u8>) {
        self.coords.save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let mut coords = self.coords;
        coords.restore(input)?;
        *self = UnitQuaternion::new_unchecked(Quaternion::from(coords));
        Ok(())
    }
}

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A blob (header, the payload written by `payload`, checksum) into `out`, replacing its contents.
pub fn write_blob(out: &mut Vec<u8>, payload: impl FnOnce(&mut Vec<u8>)) {
    out.clear();
    out.extend_from_slice(&SNAPSHOT_MAGIC);
    SNAPSHOT_FORMAT_VERSION.save(out);
    0u64.save(out); // the total length, patched below
    payload(out);
    let total = (out.len() + CHECKSUM_LEN) as u64;
    out[12..HEADER_LEN].copy_from_slice(&total.to_le_bytes());
    let checksum = fnv1a64(out);
    checksum.save(out);
}

/// Check a blob's header, length and checksum; a reader over its payload.
pub fn open_blob(bytes: &[u8]) -> Result<Reader<'_>, SnapshotError> {
    let mut r = Reader::new(bytes);
    if r.take(SNAPSHOT_MAGIC.len())? != SNAPSHOT_MAGIC {
        return Err(SnapshotError::BadMagic);
    }
    let version = r.u32()?;
    if version != SNAPSHOT_FORMAT_VERSION {
        return Err(SnapshotError::Version {
            found: version,
            expected: SNAPSHOT_FORMAT_VERSION,
        });
    }
    let declared = r.u64()?;
    if declared != bytes.len() as u64 || bytes.len() < HEADER_LEN + CHECKSUM_LEN {
        return Err(SnapshotError::Length {
            declared,
            actual: bytes.len(),
        });
    }
    let (body, tail) = bytes.split_at(bytes.len() - CHECKSUM_LEN);
    let stored = Reader::new(tail).u64()?;
    let computed = fnv1a64(body);
    if stored != computed {
        return Err(SnapshotError::Checksum { stored, computed });
    }
    Ok(Reader {
        bytes: body,
        position: HEADER_LEN,
    })
}

/// Err unless the saved value equals this controller's (settings the state only fits).
pub fn expect_same<T: std::fmt::Display + PartialEq>(
    what: &'static str,
    saved: T,
    current: T,
) -> Result<(), SnapshotError> {
    if saved == current {
        Ok(())
    } else {
        Err(SnapshotError::Mismatch {
            what,
            saved: saved.to_string(),
            current: current.to_string(),
        })
    }
}

/// A tag byte that must be one of `0..count` (enum variants).
pub fn read_tag(
    input: &mut Reader<'_>,
    what: &'static str,
    count: u8,
) -> Result<u8, SnapshotError> {
    let tag = input.u8()?;
    if tag < count {
        Ok(tag)
    } else {
        Err(SnapshotError::Invalid {
            what,
            value: tag.into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn round_trip<T: Snapshot>(value: &T, mut into: T) -> T {
        let mut out = Vec::new();
        value.save(&mut out);
        let mut r = Reader::new(&out);
        into.restore(&mut r).unwrap();
        r.finish().unwrap();
        into
    }

    #[test]
    fn primitives_round_trip_bit_for_bit() {
        for x in [
            0.0,
            -0.0,
            1.5,
            f64::MIN_POSITIVE / 3.0,
            f64::INFINITY,
            f64::NAN,
        ] {
            assert_eq!(round_trip(&x, 7.0).to_bits(), x.to_bits());
        }
        let nan_payload = f64::from_bits(0x7ff8_0000_dead_beef);
        assert_eq!(
            round_trip(&nan_payload, 0.0).to_bits(),
            nan_payload.to_bits()
        );
        assert_eq!(round_trip(&-3.25f32, 0.0).to_bits(), (-3.25f32).to_bits());
        assert!(round_trip(&true, false));
        assert_eq!(round_trip(&200u8, 0), 200);
        assert_eq!(round_trip(&u32::MAX, 0), u32::MAX);
        assert_eq!(round_trip(&u64::MAX, 0), u64::MAX);
        assert_eq!(round_trip(&-5i64, 0), -5);
        assert_eq!(round_trip(&123_456usize, 0), 123_456);
        assert_eq!(round_trip(&[1.0, 2.0, 3.0], [0.0; 3]), [1.0, 2.0, 3.0]);
        assert_eq!(round_trip(&(4u8, 2.5), (0, 0.0)), (4, 2.5));
    }

    #[test]
    fn containers_round_trip_and_resize() {
        assert_eq!(round_trip(&vec![1u32, 2, 3], vec![9; 7]), vec![1, 2, 3]);
        assert_eq!(
            round_trip(&Vec::<u32>::new(), vec![9; 2]),
            Vec::<u32>::new()
        );
        assert_eq!(round_trip(&Some(4.0), None), Some(4.0));
        assert_eq!(round_trip(&None::<f64>, Some(1.0)), None);
        let m = Matrix3::from_fn(|r, c| (r * 3 + c) as f64 + 0.1);
        assert_eq!(round_trip(&m, Matrix3::zeros()), m);
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        let back = round_trip(&q, UnitQuaternion::identity());
        assert!(back
            .coords
            .iter()
            .zip(q.coords.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        let v = Vector3::new(1.0, -2.0, 3.0);
        assert_eq!(round_trip(&v, Vector3::zeros()), v);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let mut x = 0.0;
        let e = x.restore(&mut Reader::new(&[1, 2, 3])).unwrap_err();
        assert!(
            matches!(
                e,
                SnapshotError::Truncated {
                    needed: 8,
                    available: 3,
                    ..
                }
            ),
            "{e}"
        );
        let mut b = false;
        assert!(matches!(
            b.restore(&mut Reader::new(&[2])),
            Err(SnapshotError::Invalid {
                what: "bool",
                value: 2
            })
        ));
        // A length prefix far beyond the bytes left is refused before allocating.
        let mut v: Vec<f64> = Vec::new();
        let mut out = Vec::new();
        u64::MAX.save(&mut out);
        assert!(matches!(
            v.restore(&mut Reader::new(&out)),
            Err(SnapshotError::Truncated { .. })
        ));
        let mut o: Option<f64> = None;
        assert!(o.restore(&mut Reader::new(&[7])).is_err());
        assert!(Reader::new(&[0]).finish().is_err());
    }

    #[test]
    fn blob_header_and_checksum_are_checked() {
        let mut blob = Vec::new();
        write_blob(&mut blob, |out| 42.0f64.save(out));
        let mut r = open_blob(&blob).unwrap();
        let mut x = 0.0;
        x.restore(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(x, 42.0);
        // Every truncation, and every single flipped bit, is refused.
        for n in 0..blob.len() {
            assert!(open_blob(&blob[..n]).is_err(), "truncated to {n}");
        }
        for i in 0..blob.len() {
            for bit in 0..8 {
                let mut bad = blob.clone();
                bad[i] ^= 1 << bit;
                assert!(open_blob(&bad).is_err(), "byte {i} bit {bit}");
            }
        }
        let mut v2 = blob.clone();
        v2[8..12].copy_from_slice(&(SNAPSHOT_FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            open_blob(&v2).unwrap_err(),
            SnapshotError::Version {
                found: SNAPSHOT_FORMAT_VERSION + 1,
                expected: SNAPSHOT_FORMAT_VERSION
            }
        );
        assert_eq!(
            open_blob(b"not a state at all..........").unwrap_err(),
            SnapshotError::BadMagic
        );
        // The FNV-1a 64 reference value of "a".
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
