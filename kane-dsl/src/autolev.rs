//! Hints for what AUTOLEV users write by habit: its commands at the start of
//! a line, its functions, its comment character and its axis numbers, each
//! answered with the `.kane` that says the same (docs/autolev.md has the
//! whole table).

/// The `.kane` for an AUTOLEV command that starts a line (`SIMPROT`,
/// `FRAMES`, ...), matched without regard to case, as AUTOLEV reads them.
pub fn command(word: &str) -> Option<&'static str> {
    let hint = match word.to_ascii_uppercase().as_str() {
        "NEWTONIAN" => "the Newtonian frame is `newtonian N` (its origin point is `No`)",
        "FRAMES" => "a frame is declared by its orientation: `frame A = rotate(N, N.z, q)`",
        "BODIES" | "BODY" => {
            "a body names its frame, mass centre, mass and inertia: `body B frame A center P mass m inertia (I1, I2, I3)`"
        }
        "PARTICLES" | "PARTICLE" => {
            "a particle is a point given a mass: `point P = No + l*A.x`, then `particle P mass m`"
        }
        "POINTS" => "a point is declared by its position: `point P = No + l*A.x`",
        "VARIABLES" => {
            "coordinates and speeds are declared apart: `coordinate q1, q2` and `speed u1, u2` (AUTOLEV's `'` rates are `q1'`)"
        }
        "MOTIONVARIABLES" | "MOTIONVARIABLE" => {
            "declare `coordinate q1, q2` and `speed u1, u2`; `kinematics q1' = u1` pairs them (the default)"
        }
        "CONSTANTS" => "constants take values: `constant m = 1 [kg], l = 0.5 [m]`",
        "SPECIFIED" => {
            "a quantity given at run time is an `input` (`input T`), or a prescribed motion (`prescribe name: q = f(t)`)"
        }
        "MASS" => "a mass belongs to its body or particle: `body B frame A center P mass m inertia (...)`",
        "INERTIA" => {
            "inertia belongs to its body: `body B frame A center P mass m inertia (I1, I2, I3)` (principal, about the mass centre in the body's frame)"
        }
        "SIMPROT" => "a simple rotation is `frame A = rotate(N, N.z, q)` (AUTOLEV's `SIMPROT(N, A, 3, q)`)",
        "GRAVITY" => "gravity is `gravity = -g*N.z`",
        "FORCE" | "FORCE_" => {
            "a force is `force on P = F*N.x`, or `force between P and Q = ...` for an action-reaction pair"
        }
        "TORQUE" | "TORQUE_" => "a torque is `torque on A = T*N.z`, or `torque between A and B = ...`",
        "DEPENDENT" => "dependent speeds are `dependent u2, u3` after the constraints that fix them",
        "CONSTRAIN" | "AUXILIARY" => {
            "a motion constraint is `constraint name: expression = 0` and its dependent speeds `dependent u2`"
        }
        "CONFIG" => "a configuration constraint is `constraint name: expression = 0` in coordinates",
        "KANE" | "FR" | "FRSTAR" | "ZERO" => {
            "the equations of motion are formed from the model itself: `kane eom FILE`"
        }
        "CODE" => "`kane gen FILE` writes the model's Rust (or `kane_codegen::compile` from a `build.rs`)",
        "INPUT" => "initial values are `initial q = 0.1`; run-time inputs are `input T`",
        "OUTPUT" => "an output names an expression: `output x = dot(pos(P, No), N.x)`",
        "AUTOZ" | "EXPAND" | "FACTOR" | "SOLVE" | "ARRANGE" | "EXPLICIT" | "RHS" | "EVALUATE" => {
            "`.kane` has no algebra commands: the engine simplifies and solves the equations itself"
        }
        _ => return None,
    };
    Some(hint)
}

/// The `.kane` for an AUTOLEV function with no function of that name.
pub fn function(name: &str) -> Option<&'static str> {
    let hint = match name.to_ascii_uppercase().as_str() {
        "EXPRESS" => {
            "a vector's components in a frame are `dot(v, A.x)`, ...; an output vector is printed in a frame with `output r = v in A`"
        }
        "MAG" | "DOT" | "CROSS" | "DT" => "functions are written in lower case: `mag`, `dot`, `cross`, `dt`",
        "UNITVEC" => "the unit vector along v is `unit(v)`",
        "SIMPROT" => "a simple rotation is `frame A = rotate(N, N.z, q)`",
        "KE" => "the kinetic energy is `ke()` (and the potential energy of gravity and springs `pe()`)",
        "MOMENTUM" => {
            "the linear momentum is `momentum()` (AUTOLEV's `MOMENTUM(LINEAR)`), the angular momentum about P `angular_momentum(P)` (`MOMENTUM(ANGULAR, P)`)"
        }
        "P_O_P" | "POS" => "the position of P from Q is `pos(P, Q)`",
        "V2PTS" | "A2PTS" | "V1PT" | "A1PT" => "velocities and accelerations follow from positions: `vel(P)`, `acc(P)`",
        _ => return None,
    };
    Some(hint)
}

/// The help for a `%` where the language has none.
pub const COMMENT: &str = "comments start with `#` (AUTOLEV's `%`)";

/// The help for an AUTOLEV axis number (`1`, `2`, `3`) where an axis vector
/// is wanted: the parent's basis vector it names.
pub fn axis_number(text: &str, parent: &str) -> Option<String> {
    let axis = match text.trim() {
        "1" => "x",
        "2" => "y",
        "3" => "z",
        _ => return None,
    };
    Some(format!(
        "the axis is a vector: `{parent}.{axis}` (or `{axis}`) for AUTOLEV's axis {}",
        text.trim()
    ))
}
