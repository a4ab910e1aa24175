//! The machine's memory speed, measured beside a suite's absolute CPU times.
//!
//! A frame's CPU stages stream each entity's columns from memory: the software rasterizer
//! evicted them from the caches while the previous frame drew. On a shared VM the memory
//! system's speed changes with the neighbours' load, and the same code then takes twice
//! as long (session 13 saw 118 and 204 ns per random read within minutes of each other).
//! Ratios taken in one run do not care; an absolute target (10k moving entities in 1 ms)
//! does, so the suites say how fast the memory was while they ran.
//!
//! Two numbers, each the best of three tries, from buffers too large to change glibc's
//! allocation thresholds (see [`chain_latency_ns`]): the latency of a chain of dependent reads
//! through random cache lines of a 64 MiB buffer (beyond the last-level cache), TLB misses
//! included as any random read pays them, and the rate of one 64 MiB copy.

use std::hint::black_box;
use std::time::Instant;

use super::report::num;

/// The bytes each probe runs over: more than a last-level cache holds (32 MiB here).
const PROBE_BYTES: usize = 64 << 20;
/// One cache line, the unit of the read chain.
const LINE_BYTES: usize = 64;
/// Reads timed per try of the chain.
const CHAIN_READS: usize = 1 << 19;

/// How fast the memory was at one moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemorySpeed {
    /// Nanoseconds per read of a dependent chain through random cache lines.
    pub latency_ns: f64,
    /// A large copy's rate, GB/s (1e9 bytes copied per second).
    pub copy_gb_s: f64,
}

impl MemorySpeed {
    /// Measures both (about half a second; 196 MiB allocated and freed again).
    #[must_use]
    pub fn measure() -> Self {
        Self {
            latency_ns: chain_latency_ns(),
            copy_gb_s: copy_gb_s(),
        }
    }

    /// "118 ns per random read, 10.5 GB/s copy".
    #[must_use]
    pub fn describe(&self) -> String {
        format!(
            "{} ns per random read, {} GB/s copy",
            num(self.latency_ns),
            num(self.copy_gb_s)
        )
    }
}

/// The chain: line `i` holds the index of the next line of one random cycle through all of
/// them (Sattolo's shuffle), so each read's address waits on the read before it.
///
/// The cycle is shuffled in place in the chain's own buffer: the probe allocates nothing
/// between 128 KiB and 32 MiB. glibc serves such sizes from `mmap` and, when one is freed,
/// raises its mmap and trim thresholds to that size for the rest of the process. That would
/// change how the software rasterizer's per-draw buffers are allocated, and so the very
/// frames the suite measures (a 4 MiB scratch list did: GL's engine ÷ floor read 1.21–1.24
/// instead of 1.03 at 1k).
fn chain_latency_ns() -> f64 {
    let lines = PROBE_BYTES / LINE_BYTES;
    let stride = LINE_BYTES / std::mem::size_of::<u32>();
    let mut chain = vec![0u32; lines * stride];
    into_cycle(&mut chain, stride, 0x9E37_79B9_7F4A_7C15);
    let mut at = 0u32;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        for _ in 0..CHAIN_READS {
            at = chain[at as usize * stride];
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / CHAIN_READS as f64);
    }
    black_box(at);
    best
}

/// One 64 MiB copy into memory already touched.
fn copy_gb_s() -> f64 {
    let from = vec![1u8; PROBE_BYTES];
    let mut to = vec![0u8; PROBE_BYTES];
    let mut best = 0.0f64;
    for _ in 0..3 {
        let start = Instant::now();
        to.copy_from_slice(black_box(&from));
        black_box(&mut to);
        best = best.max(PROBE_BYTES as f64 / start.elapsed().as_secs_f64() / 1e9);
    }
    best
}

/// Makes every `stride`-th entry of `entries` (`n` of them) a permutation of `0..n` that
/// is one cycle through all of them (Sattolo's shuffle): following `i → entries[i·stride]`
/// from any start visits every index before it returns.
fn into_cycle(entries: &mut [u32], stride: usize, seed: u64) {
    let n = entries.len() / stride;
    for i in 0..n {
        entries[i * stride] = i as u32;
    }
    let mut next_random = xorshift(seed);
    for i in (1..n).rev() {
        let j = (next_random() % i as u64) as usize;
        entries.swap(i * stride, j * stride);
    }
}

/// Pseudo-random numbers from `seed` (xorshift64).
fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_read_chain_is_one_cycle_through_every_line() {
        let (n, stride) = (1000, 3);
        let mut entries = vec![0u32; n * stride];
        into_cycle(&mut entries, stride, 7);
        let (mut at, mut steps) = (0u32, 0);
        loop {
            at = entries[at as usize * stride];
            steps += 1;
            if at == 0 {
                break;
            }
        }
        assert_eq!(
            steps, n,
            "the chain visits every line once before it returns"
        );
    }

    #[test]
    fn a_measured_speed_is_positive_and_finite() {
        let m = MemorySpeed::measure();
        assert!(
            m.latency_ns.is_finite() && m.latency_ns > 0.0,
            "latency {} ns",
            m.latency_ns
        );
        assert!(
            m.copy_gb_s.is_finite() && m.copy_gb_s > 0.0,
            "copy {} GB/s",
            m.copy_gb_s
        );
        assert!(m.describe().contains("ns per random read"));
    }
}
