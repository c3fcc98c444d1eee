//! The leg's right-hand side and its parts, at the static starts of the
//! extension's Medial Pivot at 30° flexion (point contacts) and normal knee
//! at 90° (condyle spheres), and of the normal knee standing in the deep
//! knee bend: the bodies' states relative to the femur (from the generated
//! frame and point motions), the tissue loads and their resultants, the
//! generated equations' constrained solve, and the whole `Leg::rhs` the
//! integrator calls; one tibial contact's gap, point and sphere; and the
//! normal knee's whole extension, its start and its motion (the run
//! `knee simulate extension` times, less writing the record); and each
//! shipped design's deep knee bend, its standing start and its motion as
//! far as it goes (`knee simulate dkb --implant NAME`), with the run's
//! steps and right-hand sides printed beside it. Time is the
//! benchmark thread's CPU time (the machines are shared; see the root
//! crate's `benches/rhs.rs`). The leg's rows alternate between the start and
//! the start a nanoradian further flexed: the leg and its contacts keep
//! their last state's results, which a run's stages, each at a new state,
//! never reuse.

use cpu_time::ThreadTime;
use criterion::Criterion;
use kane_runtime::Dynamics;
use knee_models::extension::run::{RunError, run, start};
use knee_models::extension::{Files, Knee, Leg};
use knee_models::geometry::{GeometryFile, Surface};
use knee_models::model::extension as g;
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Duration;

fn cpu_time(iters: u64, mut f: impl FnMut()) -> Duration {
    let clock = ThreadTime::now();
    for _ in 0..iters {
        f();
    }
    clock.elapsed()
}

/// [`cpu_time`] of `f` at each of `xs` in turn.
fn alternating(iters: u64, xs: &[[f64; g::NX]; 2], mut f: impl FnMut(&[f64; g::NX])) -> Duration {
    let mut k = 0;
    cpu_time(iters, || {
        k ^= 1;
        f(black_box(&xs[k]));
    })
}

fn main() {
    let mut c = Criterion::default().without_plots().configure_from_args();
    let extension = |implant: &str| Files {
        implant: Files::implant_path(implant),
        ..Files::extension_defaults()
    };
    for (label, files, flexion) in [
        ("Medial Pivot at 30°", extension("medial_pivot"), Some(30.0)),
        ("normal knee at 90°", extension("normal"), Some(90.0)),
        ("normal knee standing in the bend", Files::bend_defaults(), None),
    ] {
        bench_leg(&mut c, label, &files, flexion);
    }
    bench_gaps(&mut c);
    bench_run(&mut c);
    bench_bends(&mut c);
    c.final_summary();
}

/// The normal knee's extension from 90° with the shipped files: finding
/// the resting start, and the motion from it to 0°.
fn bench_run(c: &mut Criterion) {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let s = start(&knee).expect("a static start");
    let mut group = c.benchmark_group("extension run, normal knee");
    group.sample_size(10);
    group.bench_function("start", |b| {
        b.iter_custom(|n| cpu_time(n, || drop(black_box(start(black_box(&knee))))))
    });
    group.bench_function("motion", |b| {
        b.iter_custom(|n| cpu_time(n, || drop(black_box(run(&knee, black_box(&s), |_| ())))))
    });
    group.finish();
}

/// Each shipped design's deep knee bend from its standing start, start and
/// motion together; a design that does not stand is reported and skipped.
/// A bend that stops early is timed to where it stops, and says so.
fn bench_bends(c: &mut Criterion) {
    let mut group = c.benchmark_group("deep knee bend, start and motion");
    group.sample_size(10);
    for name in Files::shipped_designs() {
        let files = Files {
            implant: Files::implant_path(&name),
            ..Files::bend_defaults()
        };
        let knee = match Knee::load(&files).map_err(|e| e.to_string()).and_then(|k| {
            start(&k).map_err(|e| e.to_string())?;
            Ok(k)
        }) {
            Ok(knee) => knee,
            Err(e) => {
                eprintln!("deep knee bend, {name}: not timed, it does not stand: {e}");
                continue;
            }
        };
        let bend = || start(&knee).ok().map(|s| run(&knee, &s, |_| ()));
        let (flexion, stats) = match bend().expect("it stood above") {
            Ok(summary) => (knee.simulation.activity.end_flexion_deg, Some(summary)),
            Err(RunError::Failed { flexion_deg, stats, .. }) => (flexion_deg, stats.map(|s| *s)),
            Err(e) => panic!("deep knee bend, {name}: {e}"),
        };
        match stats {
            Some(s) => eprintln!(
                "deep knee bend, {name}: to {flexion:.1}°, {} steps ({} rejected), {} right-hand sides, {:.1} us each",
                s.steps,
                s.rejected,
                s.rhs_evaluations,
                1e6 * s.rhs_seconds / s.rhs_evaluations.max(1) as f64
            ),
            None => eprintln!("deep knee bend, {name}: to {flexion:.1}° (a failed step: no counts)"),
        }
        group.bench_function(name.as_str(), |b| {
            b.iter_custom(|n| cpu_time(n, || drop(black_box(bend()))))
        });
    }
    group.finish();
}

/// The leg's right-hand side and its parts at the static start of the
/// knee of `files` at `flexion` degrees (the activity's start if `None`).
fn bench_leg(c: &mut Criterion, label: &str, files: &Files, flexion: Option<f64>) {
    let mut knee = Knee::load(files).expect("the shipped files load");
    if let Some(f) = flexion {
        knee.simulation.activity.start_flexion_deg = f;
    }
    let s = start(&knee).expect("a static start");
    let leg = Leg::new(&knee);
    let mut nudged = s.x;
    nudged[0] += 1e-9;
    let xs = [s.x, nudged];
    let w = leg.wrenches(&s.x, &s.drive);
    let mut group = c.benchmark_group(format!("leg, {label}"));
    group.bench_function("body states", |b| {
        b.iter_custom(|n| {
            alternating(n, &xs, |x| {
                black_box(knee.body_states(x));
            })
        })
    });
    group.bench_function("tissues and resultants", |b| {
        b.iter_custom(|n| {
            alternating(n, &xs, |x| {
                black_box(leg.wrenches(x, &s.drive));
            })
        })
    });
    group.bench_function("generated rhs", |b| {
        b.iter_custom(|n| {
            alternating(n, &xs, |x| {
                black_box(knee.equations.rhs(&knee.host, 0.0, x, &w).ok());
            })
        })
    });
    group.bench_function("Leg::rhs", |b| {
        b.iter_custom(|n| alternating(n, &xs, |x| drop(black_box(leg.rhs(0.0, x, &s.drive)))))
    });
    group.finish();
}

/// One tibial contact's gap with its gradient and Hessian, uncached: the
/// point contact's height field against the condyle sphere's offset surface
/// (the foot found by Newton), on the normal knee's lateral plateau.
fn bench_gaps(c: &mut Criterion) {
    let file = GeometryFile::load(Files::implant_path("normal")).expect("the normal knee loads");
    let plateau = file.surface("tibia_lateral").expect("a plateau").clone();
    let r = file.path("femur_lateral").expect("a condyle").condyle_radius;
    let on = plateau
        .frame()
        .point_to_body(&Vector3::new(-0.004, 0.002, plateau.height(&[], -0.004, 0.002)));
    let centre = on + Vector3::from(plateau.normal(&[], -0.004, 0.002)) * r;
    let mut group = c.benchmark_group("tibial contact gap");
    group.bench_function("point on the height field", |b| {
        b.iter_custom(|n| {
            cpu_time(n, || {
                black_box(plateau.gap(black_box(&on)));
            })
        })
    });
    group.bench_function("sphere on the offset surface", |b| {
        b.iter_custom(|n| {
            cpu_time(n, || {
                black_box(plateau.sphere_gap(black_box(&centre), r));
            })
        })
    });
    // As the equations ask: a Newton step (10 µm) from the last foot.
    let (_, foot) = plateau.sphere_gap_near(&centre, r, None).expect("a foot");
    let moved = centre + Vector3::new(1e-5, -1e-5, 0.0);
    group.bench_function("sphere from a nearby foot", |b| {
        b.iter_custom(|n| {
            cpu_time(n, || {
                black_box(plateau.sphere_gap_near(black_box(&moved), r, Some(&foot)));
            })
        })
    });
    group.finish();
}
