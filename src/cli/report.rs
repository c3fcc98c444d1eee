//! The `eom`, `eval` and `lin` reports, as text or JSON.

use super::Failure;
use super::args::Point;
use super::params::overrides;
use kane_codegen::Symbol;
use kane_codegen::eval::Values;
use kane_codegen::linearize::linearize;
use kane_codegen::model::Built;
use kane_dsl::SourceMap;
use nalgebra::DMatrix;
use serde_json::{Map, Value, json};
use std::io::Write;
use std::path::Path;

fn emit(out: &mut dyn Write, text: &str) -> Result<(), Failure> {
    out.write_all(text.as_bytes())
        .map_err(|e| Failure::Model(format!("cannot write the output: {e}")))
}

/// `kane eom`: the equations, readably.
pub fn eom(b: &Built, out: &mut dyn Write) -> Result<(), Failure> {
    emit(out, &b.listing())
}

/// `kane gen`: the Rust module, to a file or `out`.
pub fn generate(b: &Built, sources: &SourceMap, path: Option<&Path>, out: &mut dyn Write) -> Result<(), Failure> {
    let code = kane_codegen::emit::emit(b, sources)?;
    match path {
        Some(p) => kane_runtime::fs::replace_file(p, &code)
            .map_err(|e| Failure::Model(format!("cannot write {}: {e}", p.display()))),
        None => emit(out, &code),
    }
}

/// The values at the requested point, made consistent with the
/// constraints.
pub(super) fn state(b: &Built, point: &Point) -> Result<(Values, kane_codegen::linearize::Partition), Failure> {
    let set = overrides(point)?;
    let names: Vec<String> = b.symbols().map(|s| s.name()).collect();
    for (n, _) in &set {
        if !names.contains(n) {
            let mut msg = format!("`{n}` is not a constant, coordinate, speed or input of `{}`", b.name);
            if let Some(s) = names.iter().find(|s| s.eq_ignore_ascii_case(n)) {
                msg.push_str(&format!(" (did you mean `{s}`?)"));
            }
            return Err(Failure::Usage(msg));
        }
    }
    Ok(b.state(&set, &Values::new())?)
}

fn names(xs: &[Symbol]) -> Value {
    xs.iter().map(|s| Value::from(s.name())).collect()
}

fn matrix(m: &DMatrix<f64>) -> Value {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| Value::from(m[(r, c)])).collect::<Value>())
        .collect()
}

/// `kane eval`: M, f, q', u', multipliers and outputs at one state.
pub fn eval(b: &Built, point: &Point, out: &mut dyn Write) -> Result<(), Failure> {
    let (values, part) = state(b, point)?;
    let eq = &b.equations;
    let ev = eq.evaluate(&values)?;
    let constrained = !eq.constraints.is_empty();
    let shown: Vec<Symbol> = if constrained {
        b.independent_speeds(&part)
    } else {
        eq.speeds.clone()
    };
    let udot: Vec<f64> = shown
        .iter()
        .map(|u| ev.udot[eq.speeds.iter().position(|x| x == u).expect("a speed")])
        .collect();
    let mut outputs = Map::new();
    for (o, v) in b
        .outputs
        .iter()
        .zip(b.evaluate_outputs(&values, ev.udot.as_slice(), &Values::new())?)
    {
        outputs.insert(o.name.clone(), if o.frame.is_some() { json!(v) } else { json!(v[0]) });
    }
    let mut multipliers = Map::new();
    for (c, l) in eq.constraints.iter().zip(ev.multipliers.iter()) {
        multipliers.insert(c.multiplier.clone(), json!(l));
    }
    let state_values: Map<String, Value> = eq
        .coordinates
        .iter()
        .chain(&eq.speeds)
        .map(|s| (s.name(), json!(values.0[s])))
        .collect();
    let mut obj = Map::new();
    obj.insert("model".into(), json!(b.name));
    obj.insert("coordinates".into(), names(&eq.coordinates));
    obj.insert("speeds".into(), names(&eq.speeds));
    if constrained {
        obj.insert("independent_speeds".into(), names(&shown));
    }
    obj.insert("state".into(), Value::Object(state_values));
    obj.insert("mass_matrix".into(), matrix(&ev.mass_matrix));
    obj.insert("forcing".into(), json!(ev.forcing.as_slice()));
    obj.insert("qdot".into(), json!(ev.qdot.as_slice()));
    obj.insert("udot".into(), json!(udot));
    obj.insert("multipliers".into(), Value::Object(multipliers));
    obj.insert("outputs".into(), Value::Object(outputs));
    if point.json {
        return emit(out, &format!("{}\n", Value::Object(obj)));
    }
    let mut text = format!("model {}\n", b.name);
    text.push_str("state:\n");
    for s in eq.coordinates.iter().chain(&eq.speeds) {
        text.push_str(&format!("  {s} = {}\n", values.0[s]));
    }
    text.push_str(&format!("mass matrix:\n{}", indent(&format!("{:.6}", ev.mass_matrix))));
    text.push_str("forcing:\n");
    for (u, f) in eq.speeds.iter().zip(ev.forcing.iter()) {
        text.push_str(&format!("  f[{u}] = {f}\n"));
    }
    text.push_str("rates:\n");
    for (q, r) in eq.coordinates.iter().zip(ev.qdot.iter()) {
        text.push_str(&format!("  {q}' = {r}\n"));
    }
    text.push_str("accelerations:\n");
    for (u, a) in shown.iter().zip(&udot) {
        text.push_str(&format!("  {u}' = {a}\n"));
    }
    if constrained {
        text.push_str("multipliers:\n");
        for (c, l) in eq.constraints.iter().zip(ev.multipliers.iter()) {
            text.push_str(&format!("  {} = {l}\n", c.multiplier));
        }
    }
    if !b.outputs.is_empty() {
        text.push_str("outputs:\n");
        for (name, v) in obj["outputs"].as_object().expect("outputs") {
            text.push_str(&format!("  {name} = {v}\n"));
        }
    }
    emit(out, &text)
}

fn indent(s: &str) -> String {
    s.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| format!("  {l}\n"))
        .collect()
}

/// `kane lin`: A, B and the eigenvalues about an operating point, with a
/// warning on `err` if the point is not an equilibrium.
pub fn lin(
    b: &Built,
    point: &Point,
    states: Option<&[String]>,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), Failure> {
    let (values, part) = state(b, point)?;
    let mut l = linearize(&b.equations, &values, &b.inputs, &part)?;
    warn_unbalanced(&l.unbalanced(&values), err);
    if let Some(keep) = states {
        let all: Vec<String> = l.states.iter().map(|s| s.name()).collect();
        let chosen: Vec<Symbol> = keep
            .iter()
            .map(|n| {
                l.states.iter().copied().find(|s| s.name() == *n).ok_or_else(|| {
                    Failure::Usage(format!(
                        "`{n}` is not an independent state; the states are {}",
                        all.join(", ")
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        l = l.keep(&chosen)?;
    }
    let mut eig: Vec<(f64, f64)> = l.eigenvalues()?.iter().map(|z| (z.re, z.im)).collect();
    eig.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if point.json {
        let mut obj = Map::new();
        obj.insert("model".into(), json!(b.name));
        obj.insert("states".into(), names(&l.states));
        obj.insert("A".into(), matrix(&l.a));
        if !l.inputs.is_empty() {
            obj.insert("inputs".into(), names(&l.inputs));
            obj.insert("B".into(), matrix(&l.b));
        }
        obj.insert("eigenvalues".into(), eig.iter().map(|(r, i)| json!([r, i])).collect());
        return emit(out, &format!("{}\n", Value::Object(obj)));
    }
    let mut text = format!(
        "model {}\nstates: {}\nA:\n{}",
        b.name,
        l.states.iter().map(|s| s.name()).collect::<Vec<_>>().join(", "),
        indent(&format!("{:.9}", l.a))
    );
    if !l.inputs.is_empty() {
        text.push_str(&format!(
            "inputs: {}\nB:\n{}",
            l.inputs.iter().map(|s| s.name()).collect::<Vec<_>>().join(", "),
            indent(&format!("{:.9}", l.b))
        ));
    }
    if eig.is_empty() {
        text.push_str("eigenvalues: none (the model has no independent states)\n");
    } else {
        text.push_str("eigenvalues:\n");
    }
    for (r, i) in &eig {
        text.push_str(&format!("  {r:+.14} {i:+.14}i\n"));
    }
    emit(out, &text)
}

/// Warns that the operating point is not an equilibrium: `A` is then the
/// Jacobian at a state the system is leaving, and its eigenvalues are not
/// the stability of anything. The result is still printed (a Jacobian at a
/// moving state has its uses); the exit code is unchanged.
fn warn_unbalanced(accelerating: &[(Symbol, f64)], err: &mut dyn Write) {
    let Some(largest) = accelerating.iter().map(|(_, a)| a.abs()).reduce(f64::max) else {
        return;
    };
    let list: Vec<String> = accelerating.iter().map(|(u, a)| format!("{u}' = {a:.3e}")).collect();
    let _ = writeln!(
        err,
        "warning: the operating point is not an equilibrium: the accelerations are not zero \
         (largest |u'| = {largest:.3e}: {}); A and the eigenvalues describe a state the system is leaving",
        list.join(", ")
    );
}
