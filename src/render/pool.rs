//! Recycled buffers. A frame's large vectors (fragment lists, triangle setups) go back to a pool
//! when dropped and serve the next frame, so steady rendering neither allocates nor touches
//! fresh pages (each fresh 4 KiB page costs a fault and a zeroing).
//!
//! A thread takes back the buffer it gave last when there is one: that buffer is still in its
//! core's cache, where another thread's would first have to be fetched from the other core.

use std::ops::{Deref, DerefMut};
use std::sync::Mutex;
use std::thread::{self, ThreadId};

/// At most this many buffers wait in a pool by default; beyond it they are freed.
const MAX_FREE: usize = 1024;

/// A pool of vectors with capacity, of plain values (so a vector keeps its contents while it
/// waits: [`Pool::take_stale`] hands them out again instead of writing every slot).
pub struct Pool<T: Copy> {
    /// Buffers given back, each with the thread that gave it.
    free: Mutex<Vec<(ThreadId, Vec<T>)>>,
    /// At most this many wait in `free`.
    limit: usize,
}

impl<T: Copy> Pool<T> {
    pub const fn new() -> Self {
        Self::with_limit(MAX_FREE)
    }

    /// A pool that keeps at most `limit` buffers (for large ones, such as whole images).
    pub const fn with_limit(limit: usize) -> Self {
        Pool {
            free: Mutex::new(Vec::new()),
            limit,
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
        if free.len() < self.limit {
            free.push((thread::current().id(), v));
        }
    }
}

impl<T: Copy> Default for Pool<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// A vector that goes back to its pool when dropped: an output image, so that the next frame's
/// is neither allocated nor cleared (at 1080p a two-solid thickness image is 25 MB). One made
/// from a plain vector has no pool.
pub struct Recycled<T: Copy + 'static> {
    values: Vec<T>,
    pool: Option<&'static Pool<T>>,
}

impl<T: Copy + 'static> Recycled<T> {
    /// `len` values from `pool` for a caller that overwrites every one: what a vector given
    /// back to it earlier held, `fill` past that.
    pub fn stale(pool: &'static Pool<T>, len: usize, fill: T) -> Self {
        Recycled {
            values: pool.take_stale(len, fill),
            pool: Some(pool),
        }
    }

    /// The values as a plain vector, which is not given back.
    pub fn into_vec(mut self) -> Vec<T> {
        std::mem::take(&mut self.values)
    }
}

impl<T: Copy + 'static> From<Vec<T>> for Recycled<T> {
    fn from(values: Vec<T>) -> Self {
        Recycled { values, pool: None }
    }
}

impl<T: Copy + 'static> Drop for Recycled<T> {
    fn drop(&mut self) {
        if let Some(pool) = self.pool {
            pool.give(std::mem::take(&mut self.values));
        }
    }
}

impl<T: Copy + 'static> Deref for Recycled<T> {
    type Target = [T];

    fn deref(&self) -> &[T] {
        &self.values
    }
}

impl<T: Copy + 'static> DerefMut for Recycled<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.values
    }
}

impl<'a, T: Copy + 'static> IntoIterator for &'a Recycled<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;

    fn into_iter(self) -> Self::IntoIter {
        self.values.iter()
    }
}

impl<T: Copy + 'static> Clone for Recycled<T> {
    fn clone(&self) -> Self {
        let mut values = self.pool.map(Pool::take).unwrap_or_default();
        values.extend_from_slice(&self.values);
        Recycled {
            values,
            pool: self.pool,
        }
    }
}

impl<T: Copy + std::fmt::Debug + 'static> std::fmt::Debug for Recycled<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.values.fmt(f)
    }
}

impl<T: Copy + PartialEq + 'static> PartialEq for Recycled<T> {
    fn eq(&self, other: &Self) -> bool {
        self.values == other.values
    }
}

impl<T: Copy + PartialEq + 'static> PartialEq<Vec<T>> for Recycled<T> {
    fn eq(&self, other: &Vec<T>) -> bool {
        &self.values == other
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
    fn a_recycled_vector_goes_back_when_dropped() {
        static POOL: Pool<u16> = Pool::with_limit(1);
        let a = Recycled::stale(&POOL, 5, 3);
        let b = a.clone();
        assert_eq!((&a[..], a == b), (&[3u16; 5][..], true));
        drop(a);
        // The pool keeps one: `b` is freed, and `a`'s values come back stale.
        drop(b);
        let mut c = Recycled::stale(&POOL, 2, 0);
        assert_eq!(&c[..], [3, 3]);
        c[1] = 9;
        assert_eq!(c.into_vec(), [3, 9]);
        assert_eq!(POOL.take().capacity(), 0);
        // A plain vector is freed, not given to any pool.
        drop(Recycled::from(vec![1u16; 4]));
        assert_eq!(POOL.take().capacity(), 0);
    }

    #[test]
    fn a_thread_takes_back_its_own_buffer_first() {
        let pool: Pool<u8> = Pool::new();
        pool.give(vec![1; 10]);
        thread::scope(|s| {
            s.spawn(|| pool.give(vec![2; 20]));
        });
        // The other thread's buffer was given last, but this thread's comes back first.
        assert_eq!(pool.take_stale(1, 0), [1]);
        assert_eq!(pool.take_stale(1, 0), [2]);
        assert_eq!(pool.take().capacity(), 0);
    }
}
