//! The open connections, so that a newcomer finding the cap reached can take the place of the
//! least productive one: a client that sent one byte and stopped, an idle keep-alive
//! connection, or else the longest-silent one. Only when every connection has a request in
//! flight is the newcomer refused.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use super::activity::Activity;

#[derive(Default)]
pub(super) struct Registry {
    slots: Mutex<Slots>,
    /// Open connections not chosen for eviction; changed under the lock, read without it.
    counted: AtomicUsize,
}

#[derive(Default)]
struct Slots {
    entries: Vec<Option<Arc<Activity>>>,
    free: Vec<usize>,
}

/// A connection's place in the registry, given back on drop.
pub(super) struct Registration {
    registry: Arc<Registry>,
    index: usize,
    pub(super) activity: Arc<Activity>,
}

impl Registry {
    fn lock(&self) -> MutexGuard<'_, Slots> {
        self.slots.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Open connections, less those told to close for a newcomer.
    pub(super) fn counted(&self) -> usize {
        self.counted.load(Ordering::Acquire)
    }

    /// A place for a new connection: at once below `max_connections`, else by evicting the
    /// least productive open connection; `None` when every one has a request in flight.
    pub(super) fn admit(self: &Arc<Self>, max_connections: usize) -> Option<Registration> {
        let mut slots = self.lock();
        if self.counted() >= max_connections {
            let victim = slots
                .entries
                .iter()
                .flatten()
                .filter(|activity| !activity.evicted.load(Ordering::Relaxed))
                .filter_map(|activity| Some((activity.unproductive()?, activity)))
                // The least productive kind first, within it the longest waiting.
                .min_by(|(a, _), (b, _)| a.0.cmp(&b.0).then(b.1.cmp(&a.1)))
                .map(|(_, activity)| activity.clone())?;
            victim.evicted.store(true, Ordering::Relaxed);
            victim.eviction.notify_one();
            self.counted.fetch_sub(1, Ordering::AcqRel);
        }
        let activity = Arc::new(Activity::new());
        let index = match slots.free.pop() {
            Some(index) => {
                slots.entries[index] = Some(activity.clone());
                index
            }
            None => {
                slots.entries.push(Some(activity.clone()));
                slots.entries.len() - 1
            }
        };
        self.counted.fetch_add(1, Ordering::AcqRel);
        Some(Registration {
            registry: self.clone(),
            index,
            activity,
        })
    }
}

impl Registration {
    /// Open connections of its registry, as [`Registry::counted`].
    pub(super) fn open_connections(&self) -> usize {
        self.registry.counted()
    }
}

impl Drop for Registration {
    fn drop(&mut self) {
        let mut slots = self.registry.lock();
        slots.entries[self.index] = None;
        slots.free.push(self.index);
        if !self.activity.evicted.load(Ordering::Relaxed) {
            self.registry.counted.fetch_sub(1, Ordering::AcqRel);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_the_cap_a_newcomer_evicts_a_part_sent_head_before_a_silent_connection() {
        let registry = Arc::new(Registry::default());
        let silent = registry.admit(2).unwrap();
        let one_byte = registry.admit(2).unwrap();
        one_byte.activity.bytes_read();
        let newcomer = registry.admit(2).expect("a place made");
        assert!(one_byte.activity.evicted.load(Ordering::Relaxed));
        assert!(!silent.activity.evicted.load(Ordering::Relaxed));
        assert_eq!(registry.counted(), 2);
        drop(one_byte);
        assert_eq!(registry.counted(), 2);
        drop(newcomer);
        assert_eq!(registry.counted(), 1);
    }

    #[test]
    fn at_the_cap_with_every_connection_busy_a_newcomer_is_refused() {
        let registry = Arc::new(Registry::default());
        let busy = registry.admit(1).unwrap();
        let _request = super::super::activity::InFlight::start(&busy.activity);
        assert!(registry.admit(1).is_none());
        assert_eq!(registry.counted(), 1);
    }
}
