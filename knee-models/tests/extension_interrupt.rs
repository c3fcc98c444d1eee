//! A stop asked for (Ctrl-C at the command) ends a start search and a run
//! at their next iteration or step, each saying so. Alone in its test
//! binary: the request is the process's.

use knee_models::extension::budget::Limit;
use knee_models::extension::run::{RunError, run, start};
use knee_models::extension::{Files, Knee, PoseError};
use knee_models::interrupt;

#[test]
fn a_requested_stop_ends_the_start_search_and_the_run() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let begun = start(&knee).expect("a start");
    interrupt::flag().store(true, std::sync::atomic::Ordering::Relaxed);
    match start(&knee) {
        Err(e @ RunError::Start(PoseError::GaveUp(g))) => {
            assert_eq!(g.limit, Limit::Interrupted);
            assert!(e.interrupted() && e.to_string().contains("interrupted"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let mut samples = 0;
    match run(&knee, &begun, |_| samples += 1) {
        Err(e @ RunError::Interrupted { .. }) => {
            assert!(e.interrupted());
            assert!(e.to_string().starts_with("interrupted at t = 0.00"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        (1..=3).contains(&samples),
        "the run stopped after its first step: {samples} samples"
    );
}
