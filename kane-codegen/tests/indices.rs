//! The generated index modules follow the model's names: a constraint's
//! row among the multipliers counts every constraint, its row in
//! `position_constraints` only the position-level ones.

use kane_codegen::model::build;

#[test]
fn position_constraint_rows_skip_the_motion_constraints() {
    let text = "model slider
coordinate x, y, z
speed vx, vy, vz
newtonian N
point P = No + x*N.x + y*N.y + z*N.z
particle P mass 1
constraint slide: dot(vel(P), N.x) = 0
constraint floor: dot(pos(P, No), N.z) = 0
constraint wall: dot(pos(P, No), N.y) = 0
";
    let checked = kane_dsl::check_text("slider.kane", text);
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    let b = build(checked.model.as_ref().expect("no errors")).expect("builds");
    let code = kane_codegen::emit::emit(&b, &checked.sources).expect("emits");
    let module = |name: &str| {
        let start = code.find(&format!("pub mod {name} {{")).expect("the module is emitted");
        code[start..start + code[start..].find('}').expect("closed")].to_owned()
    };
    let multipliers = module("multiplier");
    let positions = module("position_constraint");
    for (line, within) in [
        ("pub const slide: usize = 0;", &multipliers),
        ("pub const floor: usize = 1;", &multipliers),
        ("pub const wall: usize = 2;", &multipliers),
        ("pub const floor: usize = 0;", &positions),
        ("pub const wall: usize = 1;", &positions),
    ] {
        assert!(within.contains(line), "{line} in {within}");
    }
    assert!(!positions.contains("slide"), "{positions}");
}
