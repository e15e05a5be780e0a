//! Recycled buffers. A frame's large vectors (fragment lists, triangle setups) go back to a pool
//! when dropped and serve the next frame, so steady rendering neither allocates nor touches
//! fresh pages (each fresh 4 KiB page costs a fault and a zeroing).

use std::sync::Mutex;

/// At most this many buffers wait in a pool; beyond it they are freed.
const MAX_FREE: usize = 1024;

/// A pool of empty vectors with capacity.
pub struct Pool<T> {
    free: Mutex<Vec<Vec<T>>>,
}

impl<T> Pool<T> {
    pub const fn new() -> Self {
        Pool {
            free: Mutex::new(Vec::new()),
        }
    }

    /// An empty vector, with the capacity of one given back earlier if there is one.
    pub fn take(&self) -> Vec<T> {
        self.free
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .pop()
            .unwrap_or_default()
    }

    /// Gives a vector back (emptied) for a later [`Pool::take`].
    pub fn give(&self, mut v: Vec<T>) {
        if v.capacity() == 0 {
            return;
        }
        v.clear();
        let mut free = self.free.lock().unwrap_or_else(|e| e.into_inner());
        if free.len() < MAX_FREE {
            free.push(v);
        }
    }
}

impl<T> Default for Pool<T> {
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
    }
}
