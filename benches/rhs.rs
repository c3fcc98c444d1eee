//! The generated right-hand side (kinematics, mass matrix and forcing, the
//! constraint terms and the LU solve), and the mass matrix and forcing
//! alone, of the planar n-link chains (n = 2, 4, 8, 16), the rolling disk
//! and the Whipple bicycle, at 256 fixed pseudo-random states; and the same right-hand
//! sides interpreted from the models' files (`kane::interpreted`, the
//! compiled tapes `kane simulate` runs) at the same states, in the same run.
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

#[path = "../tests/support/splitmix.rs"]
mod splitmix;

#[macro_use]
#[path = "../tests/support/generated.rs"]
mod generated_modules;

generated!(
    n_link_pendulum_2,
    n_link_pendulum_4,
    n_link_pendulum_8,
    n_link_pendulum_16,
    rolling_disk,
    whipple_bicycle
);

/// States in [-1, 1) from a fixed SplitMix64 sequence.
fn states<const N: usize>() -> Vec<[f64; N]> {
    let mut next = splitmix::uniform(0x5eed);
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

/// `models/NAME.kane` compiled to tapes, with its default constants.
fn interpreted(name: &str) -> kane::interpreted::Interpreted {
    let path = format!("{}/models/{name}.kane", env!("CARGO_MANIFEST_DIR"));
    let checked = kane::dsl::check_file(std::path::Path::new(&path)).expect("the model file");
    let b = kane::codegen::model::build(checked.model.as_ref().expect("no errors")).expect("builds");
    let (values, _) = b.state(&[], &kane::codegen::eval::Values::new()).expect("a state");
    let constants: Vec<f64> = b.constants.iter().map(|c| values.0[c]).collect();
    kane::interpreted::Interpreted::new(&b, &constants).expect("compiles")
}

macro_rules! bench_interpreted {
    ($group:expr, $label:expr, $m:ident) => {{
        use kane_runtime::System;
        let model = interpreted(stringify!($m));
        let xs: Vec<Vec<f64>> = states::<{ $m::NX }>().iter().map(|x| x.to_vec()).collect();
        let r = vec![0.0; $m::NR];
        $group.bench_function(BenchmarkId::new("rhs", $label), |b| {
            let mut i = 0;
            b.iter_custom(|iters| {
                cpu_time(iters, || {
                    i = (i + 1) % xs.len();
                    black_box(model.rhs(0.0, black_box(&xs[i]), &r)).ok();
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
    bench_rhs!(g, "rolling_disk", rolling_disk);
    bench_rhs!(g, "whipple_bicycle", whipple_bicycle);
    g.finish();
    let mut g = c.benchmark_group("interpreted");
    g.throughput(Throughput::Elements(1));
    bench_interpreted!(g, "n_link_2", n_link_pendulum_2);
    bench_interpreted!(g, "n_link_4", n_link_pendulum_4);
    bench_interpreted!(g, "n_link_8", n_link_pendulum_8);
    bench_interpreted!(g, "n_link_16", n_link_pendulum_16);
    bench_interpreted!(g, "rolling_disk", rolling_disk);
    bench_interpreted!(g, "whipple_bicycle", whipple_bicycle);
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
