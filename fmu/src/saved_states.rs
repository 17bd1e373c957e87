//! The FMU states an instance handed out (fmi2GetFMUstate, fmi2DeSerializeFMUstate) and not freed
//! yet. The importer holds only an [`FmuStateId`]; an id that is not in the list (never handed
//! out, already freed, or another instance's) is refused: ids are unique in the process and
//! never reused.

use crate::simulation::Simulation;
use crate::status::{CallResult, Failure};
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The next id handed out, by any instance of the process.
static NEXT_ID: AtomicUsize = AtomicUsize::new(1);

/// The importer's handle of one saved FMU state (never 0, which is C's NULL).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuStateId(NonZeroUsize);

impl FmuStateId {
    /// None for 0.
    pub fn new(id: usize) -> Option<Self> {
        NonZeroUsize::new(id).map(FmuStateId)
    }

    pub fn get(self) -> usize {
        self.0.get()
    }
}

#[derive(Debug, Default)]
pub(crate) struct SavedStates {
    states: Vec<(FmuStateId, Box<Simulation>)>,
}

impl SavedStates {
    /// Keep `sim` under a new id.
    pub(crate) fn insert(&mut self, sim: Simulation) -> FmuStateId {
        let id = FmuStateId::new(NEXT_ID.fetch_add(1, Ordering::Relaxed))
            .expect("ids count up from 1 and a usize does not wrap in a process's life");
        self.states.push((id, Box::new(sim)));
        id
    }

    fn index(&self, id: FmuStateId) -> CallResult<usize> {
        self.states
            .iter()
            .position(|(i, _)| *i == id)
            .ok_or_else(|| {
                Failure::error(format!(
                    "FMU state {} is not an FMU state of this instance (or was freed)",
                    id.get()
                ))
            })
    }

    pub(crate) fn get(&self, id: FmuStateId) -> CallResult<&Simulation> {
        Ok(&self.states[self.index(id)?].1)
    }

    pub(crate) fn get_mut(&mut self, id: FmuStateId) -> CallResult<&mut Simulation> {
        let i = self.index(id)?;
        Ok(&mut self.states[i].1)
    }

    pub(crate) fn remove(&mut self, id: FmuStateId) -> CallResult {
        let i = self.index(id)?;
        self.states.swap_remove(i);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn freed_and_unknown_states_are_refused_and_ids_are_not_reused() {
        let mut saved = SavedStates::default();
        let a = saved.insert(Simulation::new());
        let b = saved.insert(Simulation::new());
        assert_ne!(a, b);
        assert!(saved.get(a).is_ok());
        saved.remove(a).unwrap();
        assert!(saved.get(a).is_err(), "freed");
        assert!(saved.remove(a).is_err(), "freed twice");
        let other = SavedStates::default().insert(Simulation::new());
        assert!(saved.get(other).is_err(), "another instance's");
        let c = saved.insert(Simulation::new());
        assert!(c != a && c != b);
        assert!(saved.get_mut(b).is_ok());
    }
}
