//! Every key of every shipped parameter and implant file, broken in each
//! way a careless edit breaks it (removed, given the wrong type, NaN, inf,
//! negative, huge, an extra element), through the library's loaders: no
//! panic, and either the file loads or its error names the file, the
//! dotted key and (where the key is still there) its line and column. A
//! NaN or an infinity must not load: no number of these files means
//! anything as one.
//!
//! A mutated file that loads is also assembled into a knee (`Knee::load`)
//! or, for a design description, built into its geometry, so that a value
//! the checks let through cannot panic later. The default run assembles
//! every `KNEE_MUTATE_STRIDE`-th (default 8) accepted case;
//! `KNEE_MUTATE_STRIDE=1` assembles them all, and `KNEE_MUTATE_TRACE=1`
//! names each case before it is assembled.
//!
//! A handful of cases also go through the `knee` binary, for its exit code
//! and message.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use knee_models::extension::{Files, Knee};
use knee_models::geometry::representative::Description;
use knee_models::geometry::{GeometryError, GeometryFile};
use knee_models::params::calibration::CalibrationFile;
use knee_models::params::reference::ReferenceFile;
use knee_models::params::{
    ControllerFile, ParamError, ParamErrorKind, SimulationFile, Subject, TissueFile, data_dir, parse,
};
use toml_edit::{DocumentMut, Item, Value};

/// One step of a key path, as the suite walks a document.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A key path written as the loaders write it (`ligament[3].via.normal`).
fn dotted(path: &[Step]) -> String {
    let mut s = String::new();
    for (n, step) in path.iter().enumerate() {
        match step {
            Step::Key(k) if n == 0 => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// What a key holds, which decides the mutations that apply.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Table,
    Int,
    Float,
    Text,
    Bool,
    /// An array whose first element is a number.
    Numbers,
    /// Any other array (of strings, of arrays, of tables).
    Array,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mutation {
    Missing,
    WrongType,
    NaN,
    /// NaN as an array's last element: a check that stops at the first.
    LastNaN,
    Inf,
    Negative,
    Huge,
    ExtraElement,
}

impl Mutation {
    fn applies(self, shape: Shape) -> bool {
        use Mutation::*;
        match shape {
            Shape::Table | Shape::Text | Shape::Bool => matches!(self, Missing | WrongType),
            Shape::Int | Shape::Float => !matches!(self, ExtraElement | LastNaN),
            Shape::Numbers => true,
            Shape::Array => matches!(self, Missing | WrongType | ExtraElement),
        }
    }
}

const MUTATIONS: [Mutation; 8] = [
    Mutation::Missing,
    Mutation::WrongType,
    Mutation::NaN,
    Mutation::LastNaN,
    Mutation::Inf,
    Mutation::Negative,
    Mutation::Huge,
    Mutation::ExtraElement,
];

fn shape_of(item: &Item) -> Shape {
    match item {
        Item::Table(_) | Item::ArrayOfTables(_) => Shape::Table,
        Item::Value(Value::InlineTable(_)) => Shape::Table,
        Item::Value(Value::Integer(_)) => Shape::Int,
        Item::Value(Value::Float(_)) => Shape::Float,
        Item::Value(Value::Boolean(_)) => Shape::Bool,
        Item::Value(Value::Array(a)) => match a.get(0) {
            Some(Value::Integer(_) | Value::Float(_)) => Shape::Numbers,
            _ => Shape::Array,
        },
        _ => Shape::Text,
    }
}

/// Every key of `item` below `path`, depth first: tables and records are
/// entered; of an array of arrays (a spline's points, a grid's rows) the
/// first element stands for the rest.
fn keys(item: &Item, path: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, Shape)>) {
    if !path.is_empty() {
        out.push((path.clone(), shape_of(item)));
    }
    let mut enter = |step: Step, child: &Item, out: &mut Vec<(Vec<Step>, Shape)>| {
        path.push(step);
        keys(child, path, out);
        path.pop();
    };
    match item {
        Item::Table(t) => {
            for (k, child) in t.iter() {
                enter(Step::Key(k.to_owned()), child, out);
            }
        }
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                enter(Step::Index(i), &Item::Table(t.clone()), out);
            }
        }
        Item::Value(Value::InlineTable(t)) => {
            for (k, v) in t.iter() {
                enter(Step::Key(k.to_owned()), &Item::Value(v.clone()), out);
            }
        }
        Item::Value(Value::Array(a)) => {
            let records = a.iter().all(|v| v.is_inline_table());
            for (i, v) in a.iter().enumerate() {
                if records || (i == 0 && v.is_array()) {
                    enter(Step::Index(i), &Item::Value(v.clone()), out);
                }
            }
        }
        _ => {}
    }
}

fn item_at<'a>(doc: &'a mut DocumentMut, path: &[Step]) -> Option<&'a mut Item> {
    let mut item = doc.as_item_mut();
    for step in path {
        item = match step {
            Step::Key(k) => item.get_mut(k.as_str())?,
            Step::Index(i) => item.get_mut(*i)?,
        };
    }
    Some(item)
}

fn remove(doc: &mut DocumentMut, path: &[Step]) {
    let (last, parent) = path.split_last().expect("a key");
    let parent = item_at(doc, parent).expect("the parent exists");
    match (last, parent) {
        (Step::Key(k), Item::Table(t)) => {
            t.remove(k);
        }
        (Step::Key(k), Item::Value(Value::InlineTable(t))) => {
            t.remove(k);
        }
        (Step::Index(i), Item::ArrayOfTables(a)) => {
            a.remove(*i);
        }
        (Step::Index(i), Item::Value(Value::Array(a))) => {
            a.remove(*i);
        }
        (step, parent) => panic!("cannot remove {step:?} from {parent:?}"),
    }
}

/// The number at `item`: itself, or an array's first (or `last`) element.
fn number_at(item: &mut Item, last: bool) -> &mut Value {
    match item {
        Item::Value(Value::Array(a)) => {
            let i = if last { a.len() - 1 } else { 0 };
            a.get_mut(i).expect("an element")
        }
        Item::Value(v) => v,
        _ => unreachable!("numbers are values"),
    }
}

/// A number changed: `int` of an integer, `float` of a float.
fn set_number(item: &mut Item, int: impl Fn(i64) -> i64, float: impl Fn(f64) -> f64) {
    let target = number_at(item, false);
    *target = match target {
        Value::Integer(i) => Value::from(int(*i.value())),
        Value::Float(x) => Value::from(float(*x.value())),
        other => panic!("not a number: {other}"),
    };
}

/// `doc` with `mutation` applied at `path`, as text.
fn mutate(doc: &DocumentMut, path: &[Step], mutation: Mutation) -> String {
    let mut doc = doc.clone();
    if mutation == Mutation::Missing {
        remove(&mut doc, path);
        return doc.to_string();
    }
    let item = item_at(&mut doc, path).expect("the key exists");
    match mutation {
        Mutation::Missing => unreachable!(),
        Mutation::WrongType => {
            *item = match shape_of(item) {
                Shape::Text => toml_edit::value(1),
                _ => toml_edit::value("wrong type"),
            };
        }
        // An integer key takes NaN and inf as floats: a type error, as it should be.
        Mutation::NaN => *number_at(item, false) = Value::from(f64::NAN),
        Mutation::LastNaN => *number_at(item, true) = Value::from(f64::NAN),
        Mutation::Inf => *number_at(item, false) = Value::from(f64::INFINITY),
        Mutation::Negative => set_number(item, |i| -i.abs() - 1, |x| -x.abs() - 1.0),
        Mutation::Huge => set_number(item, |_| i64::MAX, |_| 1e300),
        Mutation::ExtraElement => {
            let a = item.as_array_mut().expect("an array");
            let last = a.get(a.len().saturating_sub(1)).cloned().unwrap_or(Value::from(0.0));
            a.push_formatted(last);
        }
    }
    doc.to_string()
}

/// Which loader reads a shipped file, by its folder.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Subject,
    Tissues,
    Controller,
    Simulation,
    Reference,
    Calibration,
    Implant,
    Design,
}

fn kind_of(rel: &Path) -> Kind {
    let s = rel.to_string_lossy();
    match () {
        _ if s.starts_with("subjects/") => Kind::Subject,
        _ if s.starts_with("tissues/") => Kind::Tissues,
        _ if s.starts_with("controller/") => Kind::Controller,
        _ if s.starts_with("simulation/") => Kind::Simulation,
        _ if s.starts_with("reference/") => Kind::Reference,
        _ if s.starts_with("calibration/") => Kind::Calibration,
        _ if s.starts_with("implants/designs/") => Kind::Design,
        _ if s.starts_with("implants/") => Kind::Implant,
        _ => panic!("no loader for {s}: add one to the suite"),
    }
}

/// Every shipped parameter and implant file, relative to the data folder.
fn shipped() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&data_dir(), &mut out);
    out.sort();
    out.into_iter()
        .map(|p| p.strip_prefix(data_dir()).unwrap().to_path_buf())
        .collect()
}

/// A load's outcome: accepted, or the error's location and message.
#[derive(Debug)]
struct Refusal {
    file: PathBuf,
    key: String,
    line_col: Option<(usize, usize)>,
    message: String,
}

impl From<ParamError> for Refusal {
    fn from(e: ParamError) -> Self {
        Refusal {
            file: e.file.clone(),
            key: e.key.to_string(),
            line_col: e.line_col,
            message: e.to_string(),
        }
    }
}

fn from_geometry(e: GeometryError) -> Refusal {
    match e {
        GeometryError::File(p) => p.into(),
        other => panic!("a load gave {other}"),
    }
}

fn load(kind: Kind, file: &Path, src: &str) -> Result<(), Refusal> {
    fn p<T: serde::de::DeserializeOwned + knee_models::params::Validate>(
        file: &Path,
        src: &str,
    ) -> Result<(), Refusal> {
        parse::<T>(file, src).map(drop).map_err(Refusal::from)
    }
    match kind {
        Kind::Subject => p::<Subject>(file, src),
        Kind::Tissues => p::<TissueFile>(file, src),
        Kind::Controller => p::<ControllerFile>(file, src),
        Kind::Simulation => p::<SimulationFile>(file, src),
        Kind::Reference => p::<ReferenceFile>(file, src),
        Kind::Calibration => p::<CalibrationFile>(file, src),
        Kind::Design => p::<Description>(file, src),
        Kind::Implant => GeometryFile::parse(src, &file.display().to_string())
            .map(drop)
            .map_err(from_geometry),
    }
}

/// A loaded file taken one stage further, where a value the checks let
/// through would meet the model: the knee assembled from it (with the
/// other files shipped), or a description's geometry built and read back.
/// An error is fine here; only a panic is not.
fn assemble(kind: Kind, rel: &Path, src: &str, scratch: &Path) {
    let path = scratch.join(rel);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, src).unwrap();
    let bend = rel.to_string_lossy().contains("deep_knee_bend");
    let mut files = if bend {
        Files::bend_defaults()
    } else {
        Files::extension_defaults()
    };
    match kind {
        Kind::Subject => files.subject = path,
        Kind::Tissues => files.tissues = path,
        Kind::Controller => files.controller = path,
        Kind::Simulation => files.simulation = path,
        Kind::Implant => files.implant = path,
        Kind::Design => {
            let d = Description::load(&path).expect("it loaded before");
            let _ = GeometryFile::parse(&d.geometry_text("mutated"), "built.toml");
            return;
        }
        Kind::Reference | Kind::Calibration => return,
    }
    let _ = Knee::load(&files);
}

/// Whether an error at `reported` saying `message` is about the key
/// `mutated` broke: the key itself, a key inside it or around it, a sibling
/// in the same entry (a rule between two keys of one ligament or one
/// surface names either), or another key whose message names the broken
/// one (`PT_lateral` is not a key of `preload`; must be at least min).
fn related(reported: &str, message: &str, mutated: &[Step]) -> bool {
    let full = dotted(mutated);
    if reported.starts_with(&full) || full.starts_with(reported) && !reported.is_empty() {
        return true;
    }
    // The entry: the first two steps (`ligament[3]`, `surfaces.tibia_medial`, `body.FEMUR`).
    let entry = dotted(&mutated[..mutated.len().min(2)]);
    let named = mutated.iter().rev().find_map(|s| match s {
        Step::Key(k) => Some(k.as_str()),
        Step::Index(_) => None,
    });
    reported.starts_with(&entry) || named.is_some_and(|k| message.contains(k))
}

#[derive(Default)]
struct Tally {
    cases: usize,
    accepted: usize,
    refused: usize,
    assembled: usize,
    loading: Duration,
    assembling: Duration,
    failures: Vec<String>,
}

impl Tally {
    fn add(&mut self, other: Tally) {
        self.cases += other.cases;
        self.accepted += other.accepted;
        self.refused += other.refused;
        self.assembled += other.assembled;
        self.loading += other.loading;
        self.assembling += other.assembling;
        self.failures.extend(other.failures);
    }
}

fn stride() -> usize {
    std::env::var("KNEE_MUTATE_STRIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(8)
}

/// Every case of the shipped file `rel`.
fn campaign(rel: &Path, stride: usize, trace: bool, scratch: &Path) -> Tally {
    let mut t = Tally::default();
    let kind = kind_of(rel);
    let src = std::fs::read_to_string(data_dir().join(rel)).unwrap();
    load(kind, rel, &src).unwrap_or_else(|e| panic!("the shipped {} does not load: {}", rel.display(), e.message));
    let doc: DocumentMut = src.parse().unwrap();
    let mut all = Vec::new();
    keys(doc.as_item(), &mut Vec::new(), &mut all);
    for (path, shape) in &all {
        for mutation in MUTATIONS.into_iter().filter(|m| m.applies(*shape)) {
            t.cases += 1;
            let case = format!("{} `{}` {mutation:?}", rel.display(), dotted(path));
            let text = mutate(&doc, path, mutation);
            let clock = Instant::now();
            let outcome = catch_unwind(AssertUnwindSafe(|| load(kind, rel, &text)));
            t.loading += clock.elapsed();
            match outcome {
                Err(_) => t.failures.push(format!("{case}: the load panicked")),
                // No number of these files means anything as NaN or infinity.
                Ok(Ok(())) if matches!(mutation, Mutation::NaN | Mutation::LastNaN | Mutation::Inf) => {
                    t.failures.push(format!("{case}: loads"));
                }
                Ok(Ok(())) => {
                    t.accepted += 1;
                    if t.accepted % stride != 0 {
                        continue;
                    }
                    t.assembled += 1;
                    if trace {
                        eprintln!("assembling {case}");
                    }
                    let clock = Instant::now();
                    let built = catch_unwind(AssertUnwindSafe(|| assemble(kind, rel, &text, scratch)));
                    t.assembling += clock.elapsed();
                    if let Err(p) = built {
                        let why = p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_default();
                        t.failures
                            .push(format!("{case}: loads, then assembling panicked: {why}"));
                    }
                }
                Ok(Err(e)) => {
                    t.refused += 1;
                    let mut wrong = Vec::new();
                    if e.file != *rel {
                        wrong.push(format!("names {}", e.file.display()));
                    }
                    if e.key.is_empty() || e.key == "(file)" {
                        wrong.push("names no key".into());
                    } else if !related(&e.key, &e.message, path) {
                        wrong.push(format!("names an unrelated key `{}`", e.key));
                    }
                    if e.line_col.is_none() && mutation != Mutation::Missing {
                        wrong.push("has no line".into());
                    }
                    if !wrong.is_empty() {
                        t.failures
                            .push(format!("{case}: the error {}: {}", wrong.join(", "), e.message));
                    }
                }
            }
        }
    }
    t
}

#[test]
fn every_key_of_every_shipped_file_survives_every_mutation() {
    let files = shipped();
    assert!(files.len() >= 20, "the shipped files: {files:?}");
    let scratch = std::env::temp_dir().join(format!("knee-mutate-{}", std::process::id()));
    // Panics are caught and counted; their default report would bury the tally.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let stride = stride();
    // A case that aborts (out of memory) leaves no tally; this names it.
    let trace = std::env::var_os("KNEE_MUTATE_TRACE").is_some();
    // The files are independent: one worker per core, each taking every n-th.
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(files.len());
    let tallies: Vec<Tally> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let (files, scratch) = (&files, &scratch);
                s.spawn(move || {
                    let mut t = Tally::default();
                    for rel in files.iter().skip(w).step_by(workers) {
                        t.add(campaign(rel, stride, trace, scratch));
                    }
                    t
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("a worker")).collect()
    });
    std::panic::set_hook(hook);
    let _ = std::fs::remove_dir_all(&scratch);
    let mut t = Tally::default();
    for one in tallies {
        t.add(one);
    }
    eprintln!(
        "{} files, {} cases: {} accepted ({} assembled, 1 in {stride}), {} refused, {} failures; \
         loading {:.1?}, assembling {:.1?} (over {workers} workers)",
        files.len(),
        t.cases,
        t.accepted,
        t.assembled,
        t.refused,
        t.failures.len(),
        t.loading,
        t.assembling,
    );
    assert!(
        t.failures.is_empty(),
        "{} of {} cases fail:\n{}",
        t.failures.len(),
        t.cases,
        t.failures.join("\n")
    );
}

/// The `knee` binary, run in a scratch folder.
fn knee(args: &[&str], dir: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_knee"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("knee runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_cli_reports_a_broken_file_with_its_key_and_line_and_exits_non_zero() {
    let dir = std::env::temp_dir().join(format!("knee-mutate-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The broken file and the line of its change.
    let write = |name: &str, rel: &str, from: &str, to: &str| {
        let src = std::fs::read_to_string(data_dir().join(rel)).unwrap();
        assert!(src.contains(from), "`{from}` not in {rel}");
        let bad = src.replacen(from, to, 1);
        let path = dir.join(name);
        std::fs::write(&path, &bad).unwrap();
        let line = bad[..bad.find(to).unwrap()].matches('\n').count() + 1;
        (path.display().to_string(), line)
    };
    let cases = [
        // An implant body typo: the key and the known bodies, not the condyle rule.
        (
            "--implant",
            "implants/normal.toml",
            "body = \"femur\"",
            "body = \"femurr\"",
            ".body`: unknown body `femurr`, expected one of femur, tibia, patella",
        ),
        (
            "--subject",
            "subjects/normal.toml",
            "mass = 12.9953",
            "mass = nan",
            ".mass`: must be a finite number, got NaN",
        ),
        (
            "--subject",
            "subjects/normal.toml",
            "inertia.de_leva = [0.268016, 0.054972, 0.268016]",
            "inertia.de_leva = [0.268016, 0.054972, 0.268016, 1.0]",
            ".inertia.de_leva`: invalid length 4",
        ),
    ];
    for (n, (option, rel, from, to, says)) in cases.into_iter().enumerate() {
        let (file, line) = write(&format!("bad{n}.toml"), rel, from, to);
        let (code, err) = knee(&["statics", option, &file, "--to", "10"], &dir);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(&format!("{file}:{line}:")) && err.contains(says), "{err}");
    }
    // A mesh that never ends.
    let (code, err) = knee(&["geometry", "fit", "/dev/zero", "--name", "s", "-o", "out.toml"], &dir);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("/dev/zero: no end after the 256 MiB limit"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_refusal_of_a_parse_error_is_located_like_a_rule_s() {
    // The suite's own check of a refusal, on one case each way, so that a
    // loosened `related` or a dropped line would show here first.
    let src = std::fs::read_to_string(data_dir().join("tissues/normal.toml")).unwrap();
    let e = parse::<TissueFile>("t.toml", &src.replacen("stiffness = ", "stiffness = \"x\" #", 1)).unwrap_err();
    assert!(matches!(e.kind, ParamErrorKind::Parse(_)), "{e}");
    assert!(e.line_col.is_some() && e.key.to_string().ends_with("stiffness"), "{e}");
    let path = vec![
        Step::Key("ligament".into()),
        Step::Index(0),
        Step::Key("stiffness".into()),
    ];
    assert!(related("ligament[0].stiffness", "", &path));
    assert!(related("ligament[0].reference_strain", "", &path));
    assert!(!related("ligament[1].stiffness", "must be positive", &path));
    assert!(related("ligament[1].stiffness", "differs from `stiffness`", &path));
}
