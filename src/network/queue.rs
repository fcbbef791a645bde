//! The channel's events and their queue order (time, then the order they were scheduled).

use super::channel::Ps;

/// What happens at a node at an instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ev {
    Arrive { node: u32, tx: u32, mw_bits: u64 },
    Mature { node: u32, tx: u32 },
    HeaderEnd { node: u32, tx: u32 },
    SigEnd { node: u32, tx: u32 },
    TxEnd { node: u32, tx: u32 },
    Grant { node: u32, gen: u32 },
    AckTimeout { node: u32, gen: u32 },
    SendAck { node: u32, to: u32, frame: u64 },
    NavEnd { node: u32 },
    Enqueue { frame: u64 },
}

/// An event in the queue: ordered by time, then by when it was scheduled (one integer, so the
/// heap compares one number), earliest first.
#[derive(Clone, Copy, Debug)]
pub(super) struct Entry {
    pub(super) key: u128,
    pub(super) ev: Ev,
}

impl Entry {
    pub(super) fn at(&self) -> Ps {
        (self.key >> 64) as Ps
    }
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    /// Reversed: the heap's greatest is the earliest.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.key.cmp(&self.key)
    }
}
