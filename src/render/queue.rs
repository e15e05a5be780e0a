//! Work handed out in order: each core takes the next item as soon as it is free.
//!
//! Rayon splits a parallel range into halves and each core works through its half, stealing
//! only when it runs dry. The bands of an image are very unequal (the rows through a solid's
//! middle hold most of the fragments), so a core can be left with the last heavy band of its
//! half while the other idles. Taken in order one at a time, the last bands handed out are the
//! bottom rows, and both cores finish together to within a band.

use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;

/// `f(i, item)` for every item of `items` (the i-th), on all cores of the current pool, each
/// core taking the next item in order when it is free; the results in item order. Which core
/// ran an item does not change its result, so neither does the thread count.
pub fn map_in_order<I, R, F>(items: I, f: F) -> Vec<R>
where
    I: Iterator + Send,
    R: Send,
    F: Fn(usize, I::Item) -> R + Sync,
{
    let queue = Mutex::new(items.enumerate());
    // A panic in `f` poisons nothing that matters here: the queue's position stays valid.
    let next = || queue.lock().unwrap_or_else(PoisonError::into_inner).next();
    let mut done: Vec<(usize, R)> = (0..rayon::current_num_threads())
        .into_par_iter()
        .with_max_len(1)
        .flat_map_iter(|_| std::iter::from_fn(|| next().map(|(i, item)| (i, f(i, item)))))
        .collect();
    done.sort_unstable_by_key(|d| d.0);
    done.into_iter().map(|d| d.1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_once_and_results_in_order() {
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut out = vec![0u64; 1000];
            let got = pool.install(|| {
                map_in_order(out.chunks_mut(7), |i, chunk| {
                    // Unequal work, so cores finish items out of order.
                    std::hint::black_box((0..(i * 7919 % 13) * 1000).sum::<usize>());
                    chunk.fill(i as u64);
                    i * 10
                })
            });
            assert_eq!(
                got,
                (0..1000usize.div_ceil(7))
                    .map(|i| i * 10)
                    .collect::<Vec<_>>()
            );
            assert!(out.iter().enumerate().all(|(k, &v)| v == (k / 7) as u64));
        }
    }
}
