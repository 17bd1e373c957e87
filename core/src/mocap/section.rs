//! One bulk section of the motion database (root positions, rotations, character frames,
//! feature rows): either owned, as a build makes it, or a view into the memory-mapped file, as
//! a load makes it. Either way it reads as a slice.
//!
//! Why a view: the MANN database is 44 MB. Copying it into fresh heap memory costs one page
//! fault per 4 KB page (about 10,900, most of a fresh process's load time on this machine);
//! a read-only file mapping is served from the page cache, 16 pages per fault.

use bytemuck::Pod;
use memmap2::Mmap;
use std::ops::Deref;
use std::sync::Arc;

/// `len` items of `T`, owned or mapped. Items are plain little-endian data (`Pod`); a mapped
/// section is created only where its bytes are aligned for `T`.
pub struct Section<T> {
    storage: Storage<T>,
}

enum Storage<T> {
    Owned(Vec<T>),
    /// `len` items from byte `offset` of `map` (aligned for `T`, checked when made).
    Mapped {
        map: Arc<Mmap>,
        offset: usize,
        len: usize,
    },
}

impl<T: Pod> Section<T> {
    /// A view of `len` items from byte `offset` of `map`; None if the bytes are out of the map
    /// or not aligned for `T`.
    pub fn mapped(map: &Arc<Mmap>, offset: usize, len: usize) -> Option<Section<T>> {
        let end = len
            .checked_mul(std::mem::size_of::<T>())?
            .checked_add(offset)?;
        let bytes = map.get(offset..end)?;
        bytemuck::try_cast_slice::<u8, T>(bytes).ok()?;
        Some(Section {
            storage: Storage::Mapped {
                map: map.clone(),
                offset,
                len,
            },
        })
    }

    /// The items as a growable vector: a mapped section is copied out first.
    pub fn to_mut(&mut self) -> &mut Vec<T> {
        if let Storage::Mapped { .. } = self.storage {
            self.storage = Storage::Owned(self.deref().to_vec());
        }
        match &mut self.storage {
            Storage::Owned(v) => v,
            Storage::Mapped { .. } => unreachable!("copied out above"),
        }
    }

    /// True if the items are a view of a mapped file.
    pub fn is_mapped(&self) -> bool {
        matches!(self.storage, Storage::Mapped { .. })
    }
}

impl<T: Pod> Deref for Section<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match &self.storage {
            Storage::Owned(v) => v,
            // In bounds and aligned: checked in `mapped`, and a map never changes.
            Storage::Mapped { map, offset, len } => {
                bytemuck::cast_slice(&map[*offset..*offset + *len * std::mem::size_of::<T>()])
            }
        }
    }
}

impl<T> From<Vec<T>> for Section<T> {
    fn from(v: Vec<T>) -> Self {
        Section {
            storage: Storage::Owned(v),
        }
    }
}

impl<T> Default for Section<T> {
    fn default() -> Self {
        Vec::new().into()
    }
}

impl<T: Pod> Clone for Section<T> {
    fn clone(&self) -> Self {
        Section {
            storage: match &self.storage {
                Storage::Owned(v) => Storage::Owned(v.clone()),
                Storage::Mapped { map, offset, len } => Storage::Mapped {
                    map: map.clone(),
                    offset: *offset,
                    len: *len,
                },
            },
        }
    }
}

impl<T: Pod + PartialEq> PartialEq for Section<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Pod + std::fmt::Debug> std::fmt::Debug for Section<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        (**self).fmt(f)
    }
}

impl<'a, T: Pod> IntoIterator for &'a Section<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}
