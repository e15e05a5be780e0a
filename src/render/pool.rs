//! Recycled buffers. A frame's large vectors (fragment lists, triangle setups) go back to a pool
//! when dropped and serve the next frame, so steady rendering neither allocates nor touches
//! fresh pages (each fresh 4 KiB page costs a fault and a zeroing).
//!
//! A thread takes back the buffer it gave last when there is one: that buffer is still in its
//! core's cache, where another thread's would first have to be fetched from the other core
//! (2-thread two-sphere sweep: 18.4 → 17.2 ms, median of 60).

use std::sync::Mutex;
use std::thread::{self, ThreadId};

/// At most this many buffers wait in a pool; beyond it they are freed.
const MAX_FREE: usize = 1024;

/// A pool of vectors with capacity, of plain values (so a vector keeps its contents while it
/// waits: [`Pool::take_stale`] hands them out again instead of writing every slot).
pub struct Pool<T: Copy> {
    /// Buffers given back, each with the thread that gave it.
    free: Mutex<Vec<(ThreadId, Vec<T>)>>,
}

impl<T: Copy> Pool<T> {
    pub const fn new() -> Self {
        Pool {
            free: Mutex::new(Vec::new()),
        }
    }

    /// An empty vector, with the capacity of one given back earlier if there is one (by this
    /// thread if it gave one).
    pub fn take(&self) -> Vec<T> {
        let mut v = self.pop();
        v.clear();
        v
    }

    /// A vector of `len` values for a caller that overwrites every one: they are what a
    /// vector given back earlier held, `fill` only past its length (so a buffer that serves
    /// frame after frame is not written twice a frame).
    pub fn take_stale(&self, len: usize, fill: T) -> Vec<T> {
        let mut v = self.pop();
        v.resize(len, fill);
        v
    }

    fn pop(&self) -> Vec<T> {
        let mut free = self.free.lock().unwrap_or_else(|e| e.into_inner());
        let me = thread::current().id();
        let mine = free.iter().rposition(|f| f.0 == me);
        match mine.or(free.len().checked_sub(1)) {
            Some(k) => free.remove(k).1,
            None => Vec::new(),
        }
    }

    /// Gives a vector back for a later [`Pool::take`] or [`Pool::take_stale`].
    pub fn give(&self, v: Vec<T>) {
        if v.capacity() == 0 {
            return;
        }
        let mut free = self.free.lock().unwrap_or_else(|e| e.into_inner());
        if free.len() < MAX_FREE {
            free.push((thread::current().id(), v));
        }
    }
}

impl<T: Copy> Default for Pool<T> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_come_back_empty_with_their_capacity() {
        let pool: Pool<u32> = Pool::new();
        let mut v = pool.take();
        assert_eq!(v.capacity(), 0);
        v.extend(0..1000);
        pool.give(v);
        let w = pool.take();
        assert!(w.is_empty() && w.capacity() >= 1000);
        pool.give(w);
        let mut v = pool.take();
        v.extend(0..10);
        pool.give(v);
        // Stale contents first, the fill value past them.
        assert_eq!(pool.take_stale(12, 7), [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 7, 7]);
        assert_eq!(pool.take_stale(3, 7), [7, 7, 7]);
    }

    #[test]
    fn a_thread_takes_back_its_own_buffer_first() {
        let pool: Pool<u8> = Pool::new();
        pool.give(vec![1; 10]);
        std::thread::scope(|s| {
            s.spawn(|| pool.give(vec![2; 20]));
        });
        // The other thread's buffer was given last, but this thread's comes back first.
        assert_eq!(pool.take_stale(1, 0), [1]);
        assert_eq!(pool.take_stale(1, 0), [2]);
        assert_eq!(pool.take().capacity(), 0);
    }
}
