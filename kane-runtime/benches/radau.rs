//! The fixed-size Radau IIA step on a stiff mechanical system the size of
//! the knee's leg: 12 masses in a chain on stiff springs (ω up to ~2000
//! rad/s) and light dampers, driven at the first, 24 states, solved on its
//! speeds (`second_order(12)`) as knee-models does. One iteration
//! integrates 0.2 s from rest with the same tolerances, so it takes the
//! same steps every time, and its time is the cost of those steps. The same
//! run on vectors (`DynRadau5`, as `kane simulate` steps a model read from
//! its file) takes the same steps and shows what the run-time size costs.
//!
//! Time is the benchmark thread's CPU time, not wall time, as in the root
//! crate's benches: the machines are shared.

use cpu_time::ThreadTime;
use criterion::Criterion;
use kane_runtime::integrate::{DynRadau5, Method, Radau5, Tolerance};
use std::hint::black_box;
use std::time::Duration;

const MASSES: usize = 12;
const N: usize = 2 * MASSES;

/// `q' = u`, `m u' = spring and damper forces of the neighbours + drive`.
fn chain(t: f64, x: &[f64; N]) -> Result<[f64; N], ()> {
    let (q, u) = x.split_at(MASSES);
    let mut rate = [0.0; N];
    rate[..MASSES].copy_from_slice(u);
    for i in 0..MASSES {
        let k = 1e6 * (1.0 + i as f64 / MASSES as f64);
        let left = if i == 0 { 0.0 } else { q[i - 1] };
        let left_u = if i == 0 { 0.0 } else { u[i - 1] };
        let mut force = -k * (q[i] - left) - 5.0 * (u[i] - left_u);
        if i + 1 < MASSES {
            let right = 1e6 * (1.0 + (i + 1) as f64 / MASSES as f64);
            force += right * (q[i + 1] - q[i]) + 5.0 * (u[i + 1] - u[i]);
        }
        if i == 0 {
            force += 1e3 * (20.0 * t).sin();
        }
        rate[MASSES + i] = force;
    }
    Ok(rate)
}

/// The tolerances of both runs.
fn tolerance() -> Tolerance {
    Tolerance::uniform(1e-6, 1e-9, 1e-14).with_speeds(MASSES, 1e-6)
}

/// Integrates the chain over 0.2 s with `method` from rest; the steps taken.
fn run<S: Clone>(method: &mut impl Method<S>, f: &mut impl FnMut(f64, &S) -> Result<S, ()>, mut x: S) -> usize {
    let (mut t, mut steps) = (0.0, 0);
    while t < 0.2 {
        let dx = f(t, &x).expect("finite");
        (t, x) = method.step(f, t, &x, &dx, 0.2).expect("steps");
        steps += 1;
    }
    black_box(x);
    steps
}

fn fixed() -> usize {
    run(
        &mut Radau5::new(tolerance(), 0.1).second_order(MASSES),
        &mut chain,
        [0.0; N],
    )
}

fn dynamic() -> usize {
    let mut f = |t: f64, x: &Vec<f64>| chain(t, &x[..].try_into().expect("N states")).map(Vec::from);
    run(
        &mut DynRadau5::new(N, tolerance(), 0.1).second_order(MASSES),
        &mut f,
        vec![0.0; N],
    )
}

fn bench(c: &mut Criterion) {
    println!(
        "radau5 chain of {MASSES}: {} steps per run, {} on vectors",
        fixed(),
        dynamic()
    );
    for (name, run) in [
        ("radau5_fixed_chain_24", fixed as fn() -> usize),
        ("radau5_dyn_chain_24", dynamic),
    ] {
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let start = ThreadTime::now();
                for _ in 0..iters {
                    black_box(run());
                }
                start.elapsed()
            })
        });
    }
}

fn main() {
    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    bench(&mut c);
    c.final_summary();
}
