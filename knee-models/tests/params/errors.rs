//! Loading errors name the file, the key and the line:column.

use knee_models::params::{ParamErrorKind, Subject, TissueFile, data_dir, parse};

fn source(rel: &str) -> String {
    std::fs::read_to_string(data_dir().join(rel)).unwrap()
}

/// The tissue file with the first occurrence of `from` replaced by `to`.
fn tissues_with(from: &str, to: &str) -> String {
    let src = source("tissues/normal.toml");
    assert!(src.contains(from), "fixture text `{from}` not in the file");
    src.replacen(from, to, 1)
}

/// 1-based line of the first occurrence of `needle`.
fn line_of(src: &str, needle: &str) -> usize {
    src[..src.find(needle).unwrap()].matches('\n').count() + 1
}

const FILE: &str = "data/tissues/bad.toml";

#[test]
fn negative_stiffness_names_file_key_and_line() {
    let src = tissues_with("stiffness = 2400.0", "stiffness = -2400.0");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "ligament[5].stiffness");
    assert!(matches!(e.kind, ParamErrorKind::Invalid(_)));
    let (line, col) = e.line_col.unwrap();
    assert_eq!(line, line_of(&src, "stiffness = -2400.0"));
    assert_eq!(col, "stiffness = ".len() + 1);
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("{FILE}:{line}:{col}: `ligament[5].stiffness`")),
        "{shown}"
    );
    assert!(shown.contains("must not be negative, got -2400"), "{shown}");
}

#[test]
fn non_unit_axis_is_refused() {
    let src = tissues_with(
        "normal = [0.0, 0.0, -1.0] }  # Med_Lig_r\n",
        "normal = [0.0, 0.1, -1.0] }  # Med_Lig_r\n",
    );
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "ligament[3].via.normal");
    assert!(e.message().contains("must be a unit vector"), "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "normal = [0.0, 0.1, -1.0]"));
}

#[test]
fn unknown_body_is_refused_where_it_is_written() {
    let src = tissues_with(
        "insertion = { body = \"TIBIA\", point = [-0.0129",
        "insertion = { body = \"TIBBIA\", point = [-0.0129",
    );
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert!(matches!(e.kind, ParamErrorKind::Parse(_)));
    assert!(e.message().contains("TIBBIA"), "{e}");
    assert!(
        e.message().contains("PELVIS"),
        "the message lists the known bodies: {e}"
    );
    assert_eq!(e.key.to_string(), "ligament[5].insertion.body");
    let (line, col) = e.line_col.unwrap();
    assert_eq!(line, line_of(&src, "TIBBIA"));
    let text = src.lines().nth(line - 1).unwrap();
    assert_eq!(col, text.find("\"TIBBIA\"").unwrap() + 1);
}

#[test]
fn unknown_key_is_refused() {
    let src = tissues_with("reference_strain = 0.060", "reference_strain = 0.060\nstifness = 10.0");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert!(e.message().contains("unknown field `stifness`"), "{e}");
    assert_eq!(e.key.to_string(), "ligament[5].stifness");
    assert_eq!(e.line_col.unwrap(), (line_of(&src, "stifness"), 1));
}

#[test]
fn missing_key_is_named_with_its_table() {
    let src = tissues_with("reference_strain = 0.060\n", "");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert!(e.message().contains("missing field `reference_strain`"), "{e}");
    assert_eq!(e.key.to_string(), "ligament[5].reference_strain");
    assert!(e.line_col.is_some());
    assert!(e.to_string().starts_with(FILE));
}

#[test]
fn unknown_body_as_a_subject_table_key_is_refused() {
    let src = source("subjects/normal.toml").replacen("[body.PAT]", "[body.PATELLA]", 1);
    let e = parse::<Subject>("subjects/bad.toml", &src).unwrap_err();
    assert!(e.message().contains("PATELLA"), "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "[body.PATELLA]"));
}

#[test]
fn subject_rules_are_checked() {
    let base = source("subjects/normal.toml");
    let cases = [
        (
            "mass = 12.9953",
            "mass = -12.9953",
            "body.FEMUR.mass",
            "must be positive",
        ),
        ("length = \"m\"", "length = \"mm\"", "units.length", "must be \"m\""),
        (
            "inertia_use = \"de_leva\"",
            "inertia_use = \"deleva\"",
            "body.FEMUR.inertia_use",
            "names no entry",
        ),
        (
            "inertia.seed = [0.0645, 0.013229, 0.0645]",
            "inertia.seed = [0.0645, 0.268, 0.0645]",
            "body.FEMUR.inertia.seed",
            "triangle inequality",
        ),
    ];
    for (from, to, key, msg) in cases {
        assert!(base.contains(from), "{from}");
        let src = base.replacen(from, to, 1);
        let e = parse::<Subject>("subjects/bad.toml", &src).unwrap_err();
        assert_eq!(e.key.to_string(), key, "{e}");
        assert!(e.message().contains(msg), "{e}");
        assert_eq!(e.line_col.unwrap().0, line_of(&src, to), "{e}");
    }
    // A body left out altogether.
    let start = base.find("[body.PAT]").unwrap();
    let end = base.find("[body.PELVIS]").unwrap();
    let src = format!("{}{}", &base[..start], &base[end..]);
    let e = parse::<Subject>("subjects/bad.toml", &src).unwrap_err();
    assert_eq!(e.key.to_string(), "body.PAT");
    assert!(e.message().contains("missing body"));
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let e = Subject::load("/nonexistent/subject.toml").unwrap_err();
    assert!(matches!(e.kind, ParamErrorKind::Io(_)));
    assert!(e.to_string().starts_with("/nonexistent/subject.toml"));
}

#[test]
fn preload_group_must_exist_and_be_non_negative() {
    let src = tissues_with("group = \"LCL\"", "group = \"LCLX\"");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "ligament[5].group");
    let src = tissues_with("LCL = 0.0", "LCL = -5.0");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "preload.LCL");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "LCL = -5.0"));
}

#[test]
fn controller_and_simulation_rules_are_checked() {
    use knee_models::params::{ControllerFile, SimulationFile};
    let ctrl = source("controller/extension.toml");
    let cases = [
        ("VI = 4.0", "VI = 7.0", "quadriceps.factors.VI", "must lie in [0.1, 6]"),
        ("VL = 0.5, ", "", "quadriceps.factors.VL", "missing muscle factor"),
        ("kp = 10648.0", "kp = -10648.0", "flexion.kp", "must not be negative"),
        ("kd = 867.0", "kd = -867.0", "relaxation.kd", "must not be negative"),
        (
            "acceleration_filter = 0.035",
            "acceleration_filter = -0.035",
            "flexion.acceleration_filter",
            "must not be negative",
        ),
    ];
    for (from, to, key, msg) in cases {
        assert!(ctrl.contains(from));
        let e = parse::<ControllerFile>("controller/bad.toml", &ctrl.replacen(from, to, 1)).unwrap_err();
        assert_eq!(e.key.to_string(), key, "{e}");
        assert!(e.message().contains(msg), "{e}");
        assert!(e.line_col.is_some(), "{e}");
    }
    let e = parse::<ControllerFile>("controller/bad.toml", &ctrl.replacen("VM = 0.5", "VX = 0.5", 1)).unwrap_err();
    assert!(e.message().contains("VX"), "{e}");
    let sim = source("simulation/extension.toml");
    let e = parse::<SimulationFile>(
        "simulation/bad.toml",
        &sim.replacen("max_time = 4.0", "max_time = 1.0", 1),
    )
    .unwrap_err();
    assert_eq!(e.key.to_string(), "integrator.max_time");
    let e = parse::<SimulationFile>("simulation/bad.toml", &sim.replacen("\"radau5\"", "\"euler\"", 1)).unwrap_err();
    assert!(e.message().contains("euler"), "{e}");
    assert_eq!(e.key.to_string(), "integrator.method");
    // The speeds' tolerance is optional, and positive when given.
    let line = sim
        .lines()
        .find(|l| l.starts_with("speed_atol"))
        .expect("a speed tolerance");
    let e = parse::<SimulationFile>(
        "simulation/bad.toml",
        &sim.replacen("speed_atol = 1e-3", "speed_atol = -1e-3", 1),
    )
    .unwrap_err();
    assert_eq!(e.key.to_string(), "integrator.speed_atol", "{e}");
    assert!(e.line_col.is_some(), "{e}");
    let without = parse::<SimulationFile>("simulation/ok.toml", &sim.replacen(line, "", 1)).expect("parses");
    assert_eq!(without.integrator.speed_atol, None);
}

#[test]
fn a_via_rule_needs_its_parameter() {
    let src = tissues_with(
        "engage = \"normal\", normal = [1.0, 0.0, 0.0],",
        "engage = \"flexion\",",
    );
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[0].via.flexion_deg");
    assert!(e.message().contains("needed"), "{e}");
    // Absent from the source, so it is located at the nearest key that is there: the via table's line.
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "engage = \"flexion\","));
    let src = tissues_with("engage = \"normal\", normal = [1.0, 0.0, 0.0],", "engage = \"normal\",");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[0].via.normal");
    let src = tissues_with("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 2.0]");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[0].via.axis");
}

#[test]
fn a_split_must_match_its_bundle() {
    let src = tissues_with(
        "{ strands = \"LCL1, LCL2\", stiffness = 1200.0",
        "{ strands = \"LCL1, LCL2\", stiffness = 1300.0",
    );
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "ligament[5].split");
    assert!(e.message().contains("add up to 2500"), "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "split = [\n  { strands = \"LCL1"));
}

#[test]
fn a_nan_or_repeated_hamstring_breakpoint_is_refused() {
    let table = "flexion_deg = [0.0, 30.0, 60.0, 90.0, 140.0]";
    for (bad, key, says) in [
        ("[0.0, nan, 60.0, 90.0, 140.0]", "hamstrings.flexion_deg[1]", "finite"),
        ("[nan, 30.0, 60.0, 90.0, 140.0]", "hamstrings.flexion_deg[0]", "finite"),
        (
            "[0.0, 30.0, 30.0, 90.0, 140.0]",
            "hamstrings.flexion_deg",
            "must increase",
        ),
    ] {
        let src = tissues_with(table, &format!("flexion_deg = {bad}"));
        let e = parse::<TissueFile>(FILE, &src).unwrap_err();
        assert_eq!(e.key.to_string(), key, "{bad}: {e}");
        assert!(e.message().contains(says), "{bad}: {e}");
        assert_eq!(e.line_col.unwrap().0, line_of(&src, bad), "{bad}: {e}");
    }
}

#[test]
fn a_damping_time_past_a_second_is_refused() {
    for bad in ["1e300", "3000.0", "inf"] {
        let src = tissues_with("damping_time = 0.003", &format!("damping_time = {bad}"));
        let e = parse::<TissueFile>(FILE, &src).unwrap_err();
        assert_eq!(e.key.to_string(), "ligament_law.damping_time", "{bad}: {e}");
        assert_eq!(e.line_col.unwrap().0, line_of(&src, "damping_time = "), "{bad}: {e}");
    }
}

#[test]
fn a_three_vector_with_a_fourth_element_is_refused() {
    use knee_models::params::Subject;
    let subject = source("subjects/normal.toml");
    let (from, to) = (
        "com = [0.003823, 0.257728, 0.000806]",
        "com = [0.003823, 0.257728, 0.000806, 1.0]",
    );
    let src = subject.replacen(from, to, 1);
    let e = parse::<Subject>("subjects/bad.toml", &src).unwrap_err();
    assert!(e.key.to_string().ends_with(".com"), "{e}");
    assert!(
        e.message().contains("invalid length 4") && e.message().contains("3 numbers"),
        "{e}"
    );
    assert_eq!(e.line_col.unwrap().0, line_of(&src, to), "{e}");

    let from = "normal = [0.0, 0.0, -1.0] }  # Med_Lig_r\n";
    let src = tissues_with(from, "normal = [0.0, 0.0, -1.0, 0.0] }  # Med_Lig_r\n");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "ligament[3].via.normal", "{e}");
    assert!(e.message().contains("invalid length 4"), "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "-1.0, 0.0]"), "{e}");
}

#[test]
fn a_preload_group_no_bundle_is_in_is_refused() {
    let src = tissues_with("MPFL = 0.0", "MPFL = 0.0\nMFPL = 10.0");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "preload.MFPL", "{e}");
    assert!(e.message().contains("no ligament bundle is in group `MFPL`"), "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "MFPL = 10.0"), "{e}");
}

#[test]
fn a_non_finite_quadriceps_maximum_is_refused() {
    use knee_models::params::ControllerFile;
    let ctrl = source("controller/extension.toml");
    let line = ctrl
        .lines()
        .find(|l| l.trim_start().starts_with("max = "))
        .expect("a max")
        .to_owned();
    for bad in ["nan", "inf"] {
        let src = ctrl.replacen(&line, &format!("max = {bad}"), 1);
        let e = parse::<ControllerFile>("controller/bad.toml", &src).unwrap_err();
        assert_eq!(e.key.to_string(), "quadriceps.max", "{bad}: {e}");
        assert!(e.message().contains("finite"), "{bad}: {e}");
        assert_eq!(
            e.line_col.unwrap().0,
            line_of(&src, &format!("max = {bad}")),
            "{bad}: {e}"
        );
    }
}

#[test]
fn the_bend_s_prescribed_motions_and_the_hip_are_checked_where_written() {
    use knee_models::params::SimulationFile;
    let bend = source("simulation/deep_knee_bend.toml");
    let src = bend.replacen("tibia_lean = [0.0, 0.25]", "tibia_lean = []", 1);
    let e = parse::<SimulationFile>("data/simulation/bad.toml", &src).unwrap_err();
    assert_eq!(e.key.to_string(), "prescribed.tibia_lean", "{e}");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "tibia_lean = []"), "{e}");
    // The bend cannot run without them; the extension needs none.
    let start = bend.find("[prescribed]").unwrap();
    let end = bend.find("[integrator]").unwrap();
    let without = format!("{}{}", &bend[..start], &bend[end..]);
    let e = parse::<SimulationFile>("data/simulation/bad.toml", &without).unwrap_err();
    assert_eq!(e.key.to_string(), "prescribed", "{e}");
    assert!(e.to_string().contains("needed by the deep knee bend"), "{e}");
    let subject = source("subjects/normal.toml");
    let src = subject.replacen("hip_rotation_stiffness = 28.65", "hip_rotation_stiffness = -1.0", 1);
    let e = parse::<Subject>("data/subjects/bad.toml", &src).unwrap_err();
    assert_eq!(e.key.to_string(), "joints.hip_rotation_stiffness", "{e}");
    assert_eq!(
        e.line_col.unwrap().0,
        line_of(&src, "hip_rotation_stiffness = -1.0"),
        "{e}"
    );
    let src = subject.replacen("tibiofemoral_rotation = 6.0", "tibiofemoral_rotation = -6.0", 1);
    let e = parse::<Subject>("data/subjects/bad.toml", &src).unwrap_err();
    assert_eq!(e.key.to_string(), "joints.damping.tibiofemoral_rotation", "{e}");
    assert_eq!(
        e.line_col.unwrap().0,
        line_of(&src, "tibiofemoral_rotation = -6.0"),
        "{e}"
    );
}

#[test]
fn an_inertia_or_a_range_with_an_extra_element_is_refused() {
    use knee_models::params::calibration::CalibrationFile;
    use knee_models::params::reference::ReferenceFile;
    fn refused<T: serde::de::DeserializeOwned + knee_models::params::Validate + std::fmt::Debug>(
        rel: &str,
        from: &str,
        to: &str,
        key_end: &str,
    ) {
        let src = source(rel).replacen(from, to, 1);
        assert!(src.contains(to), "fixture text `{from}` not in {rel}");
        let e = parse::<T>(rel, &src).unwrap_err();
        assert!(e.key.to_string().ends_with(key_end), "{e}");
        assert!(e.message().contains("invalid length"), "{e}");
        assert_eq!(e.line_col.unwrap().0, line_of(&src, to), "{e}");
    }
    refused::<Subject>(
        "subjects/normal.toml",
        "inertia.de_leva = [0.268016, 0.054972, 0.268016]",
        "inertia.de_leva = [0.268016, 0.054972, 0.268016, 9.0]",
        "inertia.de_leva",
    );
    refused::<ReferenceFile>(
        "reference/extension.toml",
        "range = [0.9, 1.0]",
        "range = [0.9, 1.0, 1.1]",
        ".range",
    );
    let calibration = source("calibration/extension.toml");
    let range = calibration
        .lines()
        .find(|l| l.starts_with("range = ["))
        .expect("a range");
    let longer = range.replacen("]", ", 0.5]", 1);
    refused::<CalibrationFile>("calibration/extension.toml", range, &longer, ".range");
}

#[test]
fn an_element_count_or_a_design_span_past_its_limit_is_refused() {
    use knee_models::geometry::representative::Description;
    // 1e18 elements loaded, then exhausted memory building the tissues.
    let src = tissues_with("elements = 4", "elements = 1000000000000000000");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert!(e.key.to_string().ends_with(".elements"), "{e}");
    assert!(e.message().contains("must be 1 to 64"), "{e}");
    assert_eq!(
        e.line_col.unwrap().0,
        line_of(&src, "elements = 1000000000000000000"),
        "{e}"
    );
    // A facet offset or a grid span of 1e300 mm loaded, then asked for more
    // knots than memory holds (a capacity-overflow panic) when built.
    let design = source("implants/designs/nkii_cpe.toml");
    for (from, to, key) in [
        (
            "facet_offset_mm = 12.0",
            "facet_offset_mm = 1e300",
            "trochlea.facet_offset_mm",
        ),
        (
            "w_range_mm = [-10.0, 10.0]",
            "w_range_mm = [-10.0, 1e300]",
            "tibia_medial.w_range_mm",
        ),
    ] {
        assert!(design.contains(from), "`{from}` not in the design");
        let src = design.replacen(from, to, 1);
        let e = parse::<Description>("designs/bad.toml", &src).unwrap_err();
        assert_eq!(e.key.to_string(), key, "{e}");
        assert!(e.message().contains("100 mm"), "{e}");
        assert_eq!(e.line_col.unwrap().0, line_of(&src, to), "{e}");
    }
}

#[test]
fn a_passive_fibre_curve_opensim_refuses_is_refused_where_it_is_written() {
    // ε1 − ε0 = 6: OpenSim's low-force stiffness 0.2 would exceed the mean slope 1/6.
    let src = tissues_with("strain_at_one_norm_force = 2.0", "strain_at_one_norm_force = 6.0");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[0].passive.strain_at_one_norm_force");
    let (line, _) = e.line_col.unwrap();
    assert_eq!(line, line_of(&src, "strain_at_one_norm_force = 6.0"));
    assert!(e.to_string().starts_with(&format!("{FILE}:{line}:")), "{e}");
    assert!(e.to_string().contains("below 1 / 0.2 = 5"), "{e}");

    let src = tissues_with("reference_length = 0.19058", "reference_length = 0.1");
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[0].passive.reference_length");
    assert_eq!(e.line_col.unwrap().0, line_of(&src, "reference_length = 0.1"));
}

#[test]
fn passive_tension_on_needs_every_muscle_s_parameters() {
    let src = tissues_with("quadriceps_passive = false", "quadriceps_passive = true");
    let vi = "[quadriceps.passive]   # vasint_r";
    let start = src.find(vi).unwrap();
    let end = start + src[start..].find("length_scale = \"femur\"\n").unwrap() + "length_scale = \"femur\"\n".len();
    let src = format!("{}{}", &src[..start], &src[end..]);
    let e = parse::<TissueFile>(FILE, &src).unwrap_err();
    assert_eq!(e.key.to_string(), "quadriceps[1].passive");
    assert!(e.to_string().contains("needed with quadriceps_passive = true"), "{e}");
}
