//! A bound on the request bodies being received at once, in bytes: a slow upload holds only
//! the room its declared length needs, never a worker's place, so slow clients cannot keep
//! genuine requests out of the worker queue; an upload that does not fit is refused at once.

use std::sync::Arc;

use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// The unit of reservation.
const KIB: usize = 1024;

#[derive(Clone, Debug)]
pub struct UploadBuffer {
    /// One permit per KiB.
    kib: Arc<Semaphore>,
    capacity_kib: usize,
}

/// Room for one body, given back when dropped.
#[derive(Debug)]
pub struct Reservation {
    _permit: Option<OwnedSemaphorePermit>,
}

impl UploadBuffer {
    pub fn new(bytes: usize) -> Self {
        let capacity_kib = bytes
            .div_ceil(KIB)
            .clamp(1, u32::MAX as usize)
            .min(Semaphore::MAX_PERMITS);
        Self {
            kib: Arc::new(Semaphore::new(capacity_kib)),
            capacity_kib,
        }
    }

    /// Room for `bytes`, or `None` at once when it is taken. An empty body needs no room; a body
    /// larger than the whole buffer may have all of it.
    pub fn try_reserve(&self, bytes: usize) -> Option<Reservation> {
        let kib = bytes.div_ceil(KIB).min(self.capacity_kib);
        if kib == 0 {
            return Some(Reservation { _permit: None });
        }
        self.kib
            .clone()
            .try_acquire_many_owned(kib as u32)
            .ok()
            .map(|permit| Reservation {
                _permit: Some(permit),
            })
    }

    /// Bytes reserved now.
    pub fn reserved_bytes(&self) -> usize {
        (self.capacity_kib - self.kib.available_permits()) * KIB
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reservations_are_refused_beyond_the_capacity_and_given_back_when_dropped() {
        let buffer = UploadBuffer::new(10 * KIB);
        let first = buffer.try_reserve(6 * KIB).unwrap();
        assert!(buffer.try_reserve(5 * KIB).is_none());
        let small = buffer.try_reserve(100).unwrap();
        assert_eq!(buffer.reserved_bytes(), 7 * KIB);
        drop(first);
        drop(small);
        assert_eq!(buffer.reserved_bytes(), 0);
        // An empty body needs nothing; one larger than the buffer takes all of it.
        let _empty = buffer.try_reserve(0).unwrap();
        let all = buffer.try_reserve(usize::MAX / 2).unwrap();
        assert!(buffer.try_reserve(1).is_none());
        drop(all);
        assert!(buffer.try_reserve(1).is_some());
    }
}
