//! `knee preload`'s solve on the shipped knee and its writing into a
//! tissue file: the values land in `[preload]` in the file's own units, and
//! the file keeps its comments.

use knee_models::extension::preload::{GROUPS, preloads, write};
use knee_models::extension::{Files, Knee};
use knee_models::params::{TissueFile, shipped};
use knee_models::tissue::PreloadSolution;

#[test]
fn the_solve_gives_a_non_negative_preload_per_group() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let s = preloads(&knee).expect("solves");
    for g in GROUPS {
        let v = s.preloads.get(g).copied().expect("every group reported");
        assert!(v >= 0.0, "{g}: {v}");
    }
    assert!(s.residual.is_finite());
}

#[test]
fn written_preloads_reload_in_the_files_units_with_its_comments() {
    let shipped = Files::extension_defaults().tissues;
    let text = shipped::read_to_string(&shipped).expect("reads");
    let dir = std::env::temp_dir().join(format!("knee-preload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("tissues.toml");
    std::fs::write(&path, &text).expect("writes");
    let tissues = TissueFile::load(&path).expect("loads");
    let solution = PreloadSolution {
        preloads: [("PCL".to_owned(), 125.44), ("MCL".to_owned(), 12.544)].into(),
        dropped: vec![],
        residual: 0.0,
    };
    write(&path, &tissues, &solution).expect("written");
    let again = TissueFile::load(&path).expect("still a valid tissue file");
    // The knee set's scale 1.12, squared: 1.2544.
    assert!((again.preload["PCL"] - 100.0).abs() < 1e-9, "{}", again.preload["PCL"]);
    assert!((again.preload["MCL"] - 10.0).abs() < 1e-9, "{}", again.preload["MCL"]);
    assert_eq!(
        again.preload["ACL"], tissues.preload["ACL"],
        "groups not solved are kept"
    );
    let written = std::fs::read_to_string(&path).expect("reads");
    for line in text.lines().filter(|l| l.trim_start().starts_with('#')) {
        assert!(written.contains(line), "comment lost: {line}");
    }
}
