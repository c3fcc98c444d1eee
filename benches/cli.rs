//! The `kane` command on the gallery, as a user runs it: `check` and `eom`
//! of the 32-link chain, `eval` and `lin` of the Whipple bicycle, and
//! `import` of SymPy's AUTOLEV chaos pendulum.
//!
//! Each run has a fresh expression arena (`kane::codegen::scoped`), as in a
//! fresh process: the arena memoises derivatives, so a second run in the
//! same one would reuse the first one's work. The run is timed in wall
//! time.

use criterion::{Criterion, SamplingMode};
use std::time::{Duration, Instant};

fn model(name: &str) -> String {
    format!("{}/models/{name}.kane", env!("CARGO_MANIFEST_DIR"))
}

/// One command line, run in a fresh arena; returns its wall time.
fn run_once(args: Vec<String>) -> Duration {
    kane::codegen::scoped(move || {
        let argv: Vec<std::ffi::OsString> = std::iter::once("kane".to_owned()).chain(args).map(Into::into).collect();
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let t0 = Instant::now();
        let code = kane::cli::run(&argv, &mut out, &mut err);
        let dt = t0.elapsed();
        assert_eq!(code, 0, "{}", String::from_utf8_lossy(&err));
        dt
    })
}

fn bench(c: &mut Criterion) {
    let chain = model("n_link_pendulum_32");
    let bicycle = model("whipple_bicycle");
    let mut cases: Vec<(&str, Vec<String>)> = vec![
        ("check n_link_pendulum_32", vec!["check".into(), chain.clone()]),
        ("eom n_link_pendulum_32", vec!["eom".into(), chain]),
        (
            "eval whipple_bicycle",
            vec![
                "eval".into(),
                bicycle.clone(),
                "--set".into(),
                "v=5".into(),
                "--json".into(),
            ],
        ),
        (
            "lin whipple_bicycle",
            vec![
                "lin".into(),
                bicycle,
                "--set".into(),
                "v=5".into(),
                "--states".into(),
                "lean,steer,lean_rate,steer_rate".into(),
                "--json".into(),
            ],
        ),
    ];
    cases.push((
        "import chaos_pendulum",
        vec![
            "import".into(),
            format!(
                "{}/tests/fixtures/autolev/chaos_pendulum.al",
                env!("CARGO_MANIFEST_DIR")
            ),
        ],
    ));
    let mut g = c.benchmark_group("kane");
    g.sampling_mode(SamplingMode::Flat).sample_size(10);
    for (name, args) in cases {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| (0..iters).map(|_| run_once(args.clone())).sum());
        });
    }
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
