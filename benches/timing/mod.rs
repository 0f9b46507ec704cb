//! Timing helpers shared by the benches that print medians beside criterion's statistics.

use std::time::Instant;

/// A fixed scalar workload (a dependent chain of integer and floating-point steps, about 1.1 ms on
/// this VM) to tell how fast the machine runs during this benchmark: the VM has slow spells of up to
/// 1.6× from one minute to the next, and every other number here moves with them, so runs are
/// compared by their ratio to this one.
pub fn reference_workload() {
    let (mut x, mut acc) = (0x9e37_79b9_7f4a_7c15u64, 0.0f64);
    for _ in 0..400_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        acc = acc * 0.999_999 + (x >> 11) as f64 * 1e-16;
    }
    std::hint::black_box(acc);
}

/// The median of `runs` timed calls of `f`, milliseconds.
pub fn median_ms(mut f: impl FnMut(), runs: usize) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}
