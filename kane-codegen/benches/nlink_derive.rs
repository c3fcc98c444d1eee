//! Derivation cost of the n-link planar chain: Kane's method
//! (`KanesMethod::equations`) plus CSE (`Program::new` over
//! `Equations::outputs`), for n = 2 ... 32 (the report also for 64).
//!
//! The expression arena memoises derivatives, so every measured derivation
//! runs in a fresh arena of its own (`kane_codegen::scoped`), timed in the
//! thread's CPU time on Linux (`CLOCK_THREAD_CPUTIME_ID`; wall time elsewhere), since the
//! 2-core machines this runs on are often shared with other builds.
//!
//! Before the timings, a report per n on stderr: op counts of the CSE'd mass
//! matrix, of `M` and `f` together and of all outputs; the time of each
//! phase; and the arena's size.

#[path = "../tests/support/nlink.rs"]
mod nlink;

use criterion::{BenchmarkId, Criterion, SamplingMode};
use kane_codegen::cse::Program;
use kane_codegen::{Expr, SymKind, Symbol};
use std::collections::HashSet;
use std::hint::black_box;
use std::time::{Duration, Instant};

const SIZES: [usize; 5] = [2, 4, 8, 16, 32];

/// The sizes of the report, which also shows that n = 64 derives in
/// seconds (too slow to time repeatedly).
const REPORTED: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// The whole derivation: equations and one CSE program over all outputs.
fn derive(n: usize) -> usize {
    let c = nlink::chain(n);
    Program::new(&c.eq.outputs()).op_count()
}

/// This thread's CPU time so far (`CLOCK_THREAD_CPUTIME_ID`). The 2-core
/// machine this runs on is often shared with other builds, so CPU time is a
/// steadier measure than wall time.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn thread_cpu() -> Option<Duration> {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable `struct timespec` for 64-bit Linux.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then(|| Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32))
}

#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn thread_cpu() -> Option<Duration> {
    None
}

/// Times `f` in CPU time if the platform reports it, else in wall time.
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let (c0, t0) = (thread_cpu(), Instant::now());
    let out = f();
    let d = match (c0, thread_cpu()) {
        (Some(a), Some(b)) => b - a,
        _ => t0.elapsed(),
    };
    (out, d)
}

fn resident_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Distinct nodes reachable from any of `es`.
fn dag_size(es: &[Expr]) -> usize {
    let mut seen = HashSet::new();
    let mut stack = es.to_vec();
    while let Some(e) = stack.pop() {
        if seen.insert(e) {
            stack.extend_from_slice(e.node().children());
        }
    }
    seen.len()
}

/// The number of nodes in the arena: a new node takes the next
/// index.
fn arena_nodes() -> usize {
    let probe = Symbol::new("__arena_probe__", SymKind::Free);
    Expr::sym(probe).index() + 1
}

struct Report {
    wall: Duration,
    kinematics: Duration,
    equations: Duration,
    cse: Duration,
    arena_nodes: usize,
    mass_dag: usize,
    outputs_dag: usize,
    mass_ops: usize,
    mass_forcing_ops: usize,
    all_ops: usize,
}

/// One derivation, phase by phase, with its sizes (call in a fresh arena).
fn report(n: usize) -> Report {
    let wall = Instant::now();
    let (model, kinematics) = timed(|| {
        let model = nlink::model(n);
        // The kinematics Kane's method needs first: mass-centre velocities
        // and accelerations, angular velocities and accelerations. Scalar
        // time derivatives and ω are memoised in the system, so `equations`
        // reuses those; point velocities are not cached and are rebuilt
        // (hash-consing then only finds the existing nodes).
        for &p in &model.centres {
            black_box(model.sys.acceleration(p).expect("acceleration"));
        }
        for &f in &model.frames {
            black_box(model.sys.alpha(f).expect("alpha"));
        }
        model
    });
    let (eq, equations) = timed(|| nlink::equations(&model));
    let outputs = eq.outputs();
    let (all_ops, cse) = timed(|| Program::new(&outputs).op_count());
    let wall = wall.elapsed();
    let arena_nodes = arena_nodes();
    let mass: Vec<Expr> = eq.mass_matrix.iter().flatten().copied().collect();
    let mut mass_forcing = mass.clone();
    mass_forcing.extend(&eq.forcing);
    Report {
        wall,
        kinematics,
        equations,
        cse,
        arena_nodes,
        mass_dag: dag_size(&mass),
        outputs_dag: dag_size(&outputs),
        mass_ops: Program::new(&mass).op_count(),
        mass_forcing_ops: Program::new(&mass_forcing).op_count(),
        all_ops,
    }
}

fn print_reports() {
    eprintln!(
        "derivation of the n-link chain; times are {} of the deriving thread",
        if thread_cpu().is_some() {
            "CPU time"
        } else {
            "wall time"
        }
    );
    eprintln!(
        "{:>3} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>10} {:>10} {:>8} {:>8} {:>8} {:>9}",
        "n",
        "kinematics",
        "equations",
        "cse",
        "cpu total",
        "wall",
        "arena nodes",
        "M dag",
        "outputs dag",
        "M ops",
        "M+f ops",
        "all ops",
        "RSS MiB"
    );
    for n in REPORTED {
        let r = kane_codegen::scoped(move || report(n));
        eprintln!(
            "{n:>3} {:>10.3?} {:>10.3?} {:>10.3?} {:>10.3?} {:>10.3?} {:>11} {:>10} {:>10} {:>8} {:>8} {:>8} {:>9.1}",
            r.kinematics,
            r.equations,
            r.cse,
            r.kinematics + r.equations + r.cse,
            r.wall,
            r.arena_nodes,
            r.mass_dag,
            r.outputs_dag,
            r.mass_ops,
            r.mass_forcing_ops,
            r.all_ops,
            resident_mib()
        );
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("nlink_derive");
    for n in SIZES {
        if n >= 16 {
            group
                .sample_size(10)
                .sampling_mode(SamplingMode::Flat)
                .warm_up_time(Duration::from_millis(500))
                .measurement_time(Duration::from_secs(if n >= 32 { 20 } else { 5 }));
        } else {
            group
                .sample_size(20)
                .warm_up_time(Duration::from_millis(500))
                .measurement_time(Duration::from_secs(3));
        }
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| kane_codegen::scoped(move || timed(|| black_box(derive(black_box(n)))).1))
                    .sum()
            })
        });
    }
    group.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    print_reports();
    bench(&mut c);
    c.final_summary();
}
