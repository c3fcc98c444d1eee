//! The extension leg's right-hand side and its parts, at the static start
//! of the Medial Pivot at 30° flexion: the tissue loads and their
//! resultants, the generated equations' constrained solve, and the whole
//! `Leg::rhs` the integrator calls. Time is the benchmark thread's CPU
//! time (the machines are shared; see the root crate's `benches/rhs.rs`).

use cpu_time::ThreadTime;
use criterion::Criterion;
use kane_runtime::Dynamics;
use knee_models::extension::run::start;
use knee_models::extension::{Files, Knee, Leg};
use knee_models::model::extension as g;
use std::hint::black_box;
use std::time::Duration;

fn cpu_time(iters: u64, mut f: impl FnMut()) -> Duration {
    let clock = ThreadTime::now();
    for _ in 0..iters {
        f();
    }
    clock.elapsed()
}

fn main() {
    let files = Files {
        implant: Files::implant_path("medial_pivot"),
        ..Files::extension_defaults()
    };
    let mut knee = Knee::load(&files).expect("the shipped files load");
    knee.simulation.activity.start_flexion_deg = 30.0;
    let s = start(&knee).expect("a static start");
    let leg = Leg::new(&knee);
    let (_, _, r) = leg.tissue_loads(&s.x, &s.drive);
    let mut c = Criterion::default().without_plots().configure_from_args();
    let mut group = c.benchmark_group("extension leg");
    group.bench_function("tissues and resultants", |b| {
        b.iter_custom(|n| cpu_time(n, || drop(black_box(leg.tissue_loads(black_box(&s.x), &s.drive)))))
    });
    group.bench_function("generated rhs", |b| {
        b.iter_custom(|n| {
            cpu_time(n, || {
                black_box(g::rhs(&knee.params, &knee.host, 0.0, black_box(&s.x), &r).ok());
            })
        })
    });
    group.bench_function("Leg::rhs", |b| {
        b.iter_custom(|n| cpu_time(n, || drop(black_box(leg.rhs(0.0, black_box(&s.x), &s.drive)))))
    });
    group.finish();
    c.final_summary();
}
