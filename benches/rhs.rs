//! The generated right-hand side (kinematics, mass matrix and forcing, the
//! constraint terms and the LU solve), and the mass matrix and forcing
//! alone, of the planar n-link chains (n = 2, 4, 8, 16) and of the Whipple
//! bicycle, at 256 fixed pseudo-random states.
//! The reference figures for the same chains (SymPy's CSE'd C under gcc
//! -O2, Pinocchio's ABA) come from `benches/reference/nlink.py`.
//!
//! Time is the benchmark thread's CPU time, not wall time: the machines
//! this runs on are shared and lose a large, varying share of wall time to
//! other tenants, which the thread's CPU clock does not count.

use cpu_time::ThreadTime;
use criterion::{BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// The thread CPU time of `iters` calls of `f`.
fn cpu_time(iters: u64, mut f: impl FnMut()) -> Duration {
    let start = ThreadTime::now();
    for _ in 0..iters {
        f();
    }
    start.elapsed()
}

#[macro_use]
#[path = "../tests/support/generated.rs"]
mod generated_modules;

generated!(
    n_link_pendulum_2,
    n_link_pendulum_4,
    n_link_pendulum_8,
    n_link_pendulum_16,
    whipple_bicycle
);

/// States in [-1, 1) from a fixed SplitMix64 sequence.
fn states<const N: usize>() -> Vec<[f64; N]> {
    let mut s: u64 = 0x5eed;
    let mut next = || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..256).map(|_| std::array::from_fn(|_| next())).collect()
}

macro_rules! bench_rhs {
    ($group:expr, $label:expr, $m:ident) => {{
        use $m as g;
        let p = g::Params::default();
        let xs = states::<{ g::NX }>();
        let r = [0.0; g::NR];
        $group.bench_function(BenchmarkId::new("rhs", $label), |b| {
            let mut i = 0;
            b.iter_custom(|iters| {
                cpu_time(iters, || {
                    i = (i + 1) % xs.len();
                    black_box(g::rhs(&p, &(), 0.0, black_box(&xs[i]), &r)).ok();
                })
            })
        });
        $group.bench_function(BenchmarkId::new("mass_forcing", $label), |b| {
            let mut i = 0;
            b.iter_custom(|iters| {
                cpu_time(iters, || {
                    i = (i + 1) % xs.len();
                    let (q, u) = g::split(black_box(&xs[i]));
                    black_box(g::mass_forcing(&p, &(), 0.0, &q, &u, &r));
                })
            })
        });
    }};
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("generated");
    g.throughput(Throughput::Elements(1));
    bench_rhs!(g, "n_link_2", n_link_pendulum_2);
    bench_rhs!(g, "n_link_4", n_link_pendulum_4);
    bench_rhs!(g, "n_link_8", n_link_pendulum_8);
    bench_rhs!(g, "n_link_16", n_link_pendulum_16);
    bench_rhs!(g, "whipple_bicycle", whipple_bicycle);
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
