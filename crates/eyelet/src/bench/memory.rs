//! The machine's memory speed, measured beside a suite's absolute CPU times.
//!
//! A frame's CPU stages stream each entity's columns from memory: the software rasterizer
//! evicted them from the caches while the previous frame drew. On a shared VM the memory
//! system's speed changes with the neighbours' load, and the same code then takes twice
//! as long (session 13 saw 118 and 204 ns per random read within minutes of each other).
//! Ratios taken in one run do not care; an absolute target (10k moving entities in 1 ms)
//! does, so the suites say how fast the memory was while they ran.
//!
//! Two numbers, each the best of three tries: the latency of a chain of dependent reads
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
fn chain_latency_ns() -> f64 {
    let lines = PROBE_BYTES / LINE_BYTES;
    let cycle = random_cycle(lines, 0x9E37_79B9_7F4A_7C15);
    let stride = LINE_BYTES / std::mem::size_of::<u32>();
    let mut chain = vec![0u32; lines * stride];
    for (i, &next) in cycle.iter().enumerate() {
        chain[i * stride] = next;
    }
    drop(cycle);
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

/// A permutation of `0..n` that is one cycle through all of them (Sattolo's shuffle):
/// following `i → cycle[i]` from any start visits every index before it returns.
fn random_cycle(n: usize, seed: u64) -> Vec<u32> {
    let mut cycle: Vec<u32> = (0..n as u32).collect();
    let mut next_random = xorshift(seed);
    for i in (1..n).rev() {
        let j = (next_random() % i as u64) as usize;
        cycle.swap(i, j);
    }
    cycle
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
        let n = 1000;
        let cycle = random_cycle(n, 7);
        let (mut at, mut steps) = (0u32, 0);
        loop {
            at = cycle[at as usize];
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
