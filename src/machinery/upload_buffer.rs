//! A bound on the request bodies being received at once, in bytes. A body holds room for the
//! bytes that have arrived, grown as they arrive: a client that declares a length or a chunked
//! body and then sends nothing holds no room at all, a slow upload only what it sent, and none
//! of them a worker's place. A body whose next bytes do not fit is refused at once (503).

use std::sync::Arc;

use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// The unit of reservation.
const KIB: usize = 1024;

/// Room is taken in steps of this many KiB, so that a body arriving in small frames does not
/// touch the semaphore for each of them (a body holds at most one step more than it sent).
const STEP_KIB: usize = 64;

#[derive(Clone, Debug)]
pub struct UploadBuffer {
    /// One permit per KiB.
    kib: Arc<Semaphore>,
    capacity_kib: usize,
}

/// Room for one body, given back when dropped.
#[derive(Debug)]
pub struct Reservation {
    buffer: UploadBuffer,
    permit: Option<OwnedSemaphorePermit>,
    kib: usize,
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

    /// An empty reservation, to grow with [`Reservation::try_grow`] as bytes arrive.
    pub fn empty(&self) -> Reservation {
        Reservation {
            buffer: self.clone(),
            permit: None,
            kib: 0,
        }
    }

    /// Room for `bytes` at once, or `None` when it is taken.
    pub(crate) fn try_reserve(&self, bytes: usize) -> Option<Reservation> {
        let mut reservation = self.empty();
        reservation.try_grow(bytes).then_some(reservation)
    }

    /// Bytes it holds at most.
    pub(crate) fn capacity_bytes(&self) -> usize {
        self.capacity_kib * KIB
    }

    /// Bytes reserved now.
    pub fn reserved_bytes(&self) -> usize {
        (self.capacity_kib - self.kib.available_permits()) * KIB
    }
}

impl Reservation {
    /// Grows the room to hold `bytes` in all, or answers `false` at once when the buffer has no
    /// room for them. A body larger than the whole buffer may have all of it.
    pub(crate) fn try_grow(&mut self, bytes: usize) -> bool {
        let needed_kib = bytes.div_ceil(KIB).min(self.buffer.capacity_kib);
        if needed_kib <= self.kib {
            return true;
        }
        let target_kib = needed_kib
            .next_multiple_of(STEP_KIB)
            .min(self.buffer.capacity_kib);
        let more = |kib: usize| {
            self.buffer
                .kib
                .clone()
                .try_acquire_many_owned((kib - self.kib) as u32)
                .ok()
        };
        // The whole step if it is free, else just what the bytes need.
        let Some((permit, kib)) = more(target_kib)
            .map(|p| (p, target_kib))
            .or_else(|| more(needed_kib).map(|p| (p, needed_kib)))
        else {
            return false;
        };
        match &mut self.permit {
            Some(held) => held.merge(permit),
            None => self.permit = Some(permit),
        }
        self.kib = kib;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reservations_are_refused_beyond_the_capacity_and_given_back_when_dropped() {
        let buffer = UploadBuffer::new(200 * KIB);
        let first = buffer.try_reserve(130 * KIB).unwrap();
        // Rounded up to a whole step (192 KiB): 8 KiB left.
        assert_eq!(buffer.reserved_bytes(), 192 * KIB);
        assert!(buffer.try_reserve(9 * KIB).is_none());
        // A step does not fit any more, the bytes themselves do.
        let small = buffer.try_reserve(100).unwrap();
        assert_eq!(buffer.reserved_bytes(), 193 * KIB);
        drop(first);
        drop(small);
        assert_eq!(buffer.reserved_bytes(), 0);
        // An empty body needs nothing; one larger than the buffer takes all of it.
        let _empty = buffer.try_reserve(0).unwrap();
        assert_eq!(buffer.reserved_bytes(), 0);
        let all = buffer.try_reserve(usize::MAX / 2).unwrap();
        assert!(buffer.try_reserve(1).is_none());
        drop(all);
        assert!(buffer.try_reserve(1).is_some());
    }

    #[test]
    fn a_reservation_grows_with_the_bytes_that_arrive() {
        let buffer = UploadBuffer::new(1024 * KIB);
        let mut body = buffer.empty();
        assert_eq!(buffer.reserved_bytes(), 0);
        assert!(body.try_grow(10));
        assert_eq!(buffer.reserved_bytes(), STEP_KIB * KIB);
        assert!(body.try_grow(STEP_KIB * KIB));
        assert_eq!(buffer.reserved_bytes(), STEP_KIB * KIB);
        assert!(body.try_grow(STEP_KIB * KIB + 1));
        assert_eq!(buffer.reserved_bytes(), 2 * STEP_KIB * KIB);
        let other = buffer.try_reserve(1024 * KIB - 2 * STEP_KIB * KIB).unwrap();
        assert!(!body.try_grow(2 * STEP_KIB * KIB + 1), "no room left");
        drop(other);
        assert!(body.try_grow(2 * STEP_KIB * KIB + 1));
        drop(body);
        assert_eq!(buffer.reserved_bytes(), 0);
    }
}
