//! Streaming stores: filling memory that nothing reads again soon (the thickness image, the
//! binned triangle setups) without first reading its lines into the cache.
//!
//! An ordinary store to a line that is not cached reads the line from memory before writing
//! it, so writing memory that is not cached moves every byte twice. Non-temporal stores
//! (x86-64 `movntdq`, part of SSE2 and so of every x86-64 CPU) combine whole lines and write
//! them to memory directly, so each byte moves once (about half the time to clear a 1080p
//! three-channel f32 image, 25 MB). Elsewhere the stores are ordinary ones.
//!
//! Streamed lines leave the cache, so this is only for output that is not read back soon.
//! Non-temporal stores are not ordered with other stores: [`fence`] must run before another
//! thread may read what was streamed.

use bytemuck::{NoUninit, Pod};

/// Whether an image of `bytes` bytes is worth streaming: one of at least 4 MB outgrows a core's
/// share of the cache, while a smaller one stays there for whoever reads it next (a terminal
/// frame's encoder), which streaming would make read it from memory.
pub fn worth_streaming(bytes: usize) -> bool {
    bytes >= 4 << 20
}

/// Sets every value of `dst` to `value`, with non-temporal stores where the target has them
/// (the bytes before the first and after the last 16-byte boundary by ordinary ones). A value
/// must be 1, 2, 4, 8 or 16 bytes, so that 16-byte words repeat it.
pub fn stream_fill<T: Pod>(dst: &mut [T], value: T) {
    const { assert!(size_of::<T>() > 0 && 16 % size_of::<T>() == 0) };
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128i, _mm_loadu_si128, _mm_stream_si128};
        let pattern = bytemuck::bytes_of(&value);
        let n = pattern.len();
        let dst: &mut [u8] = bytemuck::cast_slice_mut(dst);
        let head = dst.as_ptr().align_offset(16).min(dst.len());
        let body = (dst.len() - head) / 16 * 16;
        let (dst_head, rest) = dst.split_at_mut(head);
        let (dst_body, dst_tail) = rest.split_at_mut(body);
        // Byte j of the slice is byte j mod n of the value.
        let fill = |bytes: &mut [u8], from: usize| {
            for (j, b) in bytes.iter_mut().enumerate() {
                *b = pattern[(from + j) % n];
            }
        };
        fill(dst_head, 0);
        let mut word = [0u8; 16];
        fill(&mut word, head);
        // SAFETY: `word` holds 16 readable bytes (an unaligned load is allowed).
        let word = unsafe { _mm_loadu_si128(word.as_ptr().cast::<__m128i>()) };
        for d in dst_body.chunks_exact_mut(16) {
            // SAFETY: `d` is 16 writable bytes starting on a 16-byte boundary (`head` above),
            // as `_mm_stream_si128` requires; SSE2 is part of every x86-64 target.
            unsafe { _mm_stream_si128(d.as_mut_ptr().cast::<__m128i>(), word) };
        }
        fill(dst_tail, head + body);
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst.fill(value);
}

/// Copies `src` into `dst` with non-temporal stores where the target has them: for a value of
/// whole 16-byte words on a 16-byte boundary, such as a struct of one cache line.
#[inline]
pub fn stream_value<T: NoUninit>(dst: &mut T, src: &T) {
    const { assert!(size_of::<T>() % 16 == 0 && align_of::<T>() % 16 == 0) };
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128i, _mm_load_si128, _mm_stream_si128};
        let (from, to) = (
            (src as *const T).cast::<__m128i>(),
            (dst as *mut T).cast::<__m128i>(),
        );
        for k in 0..size_of::<T>() / 16 {
            // SAFETY: both point to a whole T, 16-byte aligned and a whole number of 16-byte
            // words (asserted above), every byte of which is initialised (`NoUninit`); the
            // words written are those of a valid T. SSE2 is part of every x86-64 target.
            unsafe { _mm_stream_si128(to.add(k), _mm_load_si128(from.add(k))) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        *dst = *src;
    }
}

/// Orders this thread's streamed stores before its later stores, so that another thread that
/// sees a later store (a task's completion) also sees what was streamed.
pub fn fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `sfence` has no operands and SSE is part of every x86-64 target. (The intrinsic
    // is safe to call from Rust 1.87 on; the crate supports 1.85.)
    #[allow(unused_unsafe)]
    unsafe {
        std::arch::x86_64::_mm_sfence();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 16-byte words, with a bool among its fields.
    #[derive(Debug, Clone, Copy, PartialEq, NoUninit)]
    #[repr(C, align(16))]
    struct Words {
        a: [u32; 7],
        b: bool,
        c: [u8; 3],
    }

    #[test]
    fn streamed_values_are_copies() {
        let values: Vec<Words> = (0..5u32)
            .map(|i| Words {
                a: std::array::from_fn(|k| i * 1000 + k as u32),
                b: i % 2 == 1,
                c: [i as u8, 0xff, 7],
            })
            .collect();
        let blank = Words {
            a: [9; 7],
            b: false,
            c: [0; 3],
        };
        let mut out = vec![blank; 9];
        for (k, v) in values.iter().enumerate() {
            stream_value(&mut out[2 * k % 9], v);
        }
        fence();
        for (k, v) in values.iter().enumerate() {
            assert_eq!(out[2 * k % 9], *v);
        }
        assert_eq!(out[1], blank, "the others are untouched");
    }

    #[test]
    fn streamed_fills_fill_exactly_the_slice_at_every_alignment_and_length() {
        for offset in 0..17 {
            for len in 0..(200 - offset) {
                let mut bytes = vec![0xeeu8; 220];
                stream_fill(&mut bytes[offset..offset + len], 3);
                fence();
                assert!(
                    bytes[offset..offset + len].iter().all(|&b| b == 3),
                    "{offset} {len}"
                );
                assert!(bytes[..offset].iter().all(|&b| b == 0xee), "{offset} {len}");
                assert!(
                    bytes[offset + len..].iter().all(|&b| b == 0xee),
                    "{offset} {len}"
                );
            }
        }
        // Four-byte values from every byte alignment: the words keep the values' phase.
        let rgba = [1u8, 2, 3, 255];
        for offset in 0..16 {
            let mut bytes = vec![0u8; 260];
            let pixels: &mut [[u8; 4]] = bytemuck::cast_slice_mut(&mut bytes[offset..offset + 240]);
            stream_fill(pixels, rgba);
            fence();
            assert!(pixels.iter().all(|p| *p == rgba), "{offset}");
        }
        let mut floats = [1.5f32, f32::NAN, -7.0, 8.0, 9.0, 10.0];
        stream_fill(&mut floats[1..], -0.0);
        let expected = [1.5f32, -0.0, -0.0, -0.0, -0.0, -0.0];
        assert_eq!(floats.map(f32::to_bits), expected.map(f32::to_bits));
    }
}
