//! Compiles the example gallery to Rust, so that the end-to-end tests run
//! the generated code against the interpreter and the benchmarks time it.
//! (The 32-link chain is left out to keep the build short; `kane gen`
//! emits it.) `tests/fixtures/surface_bead.kane` is the host-jet tests'
//! model.

fn main() {
    kane_codegen::compile::models(&[
        "models/pendulum.kane",
        "models/double_pendulum.kane",
        "models/spherical_pendulum.kane",
        "models/rolling_disk.kane",
        "models/free_body.kane",
        "models/n_link_pendulum_2.kane",
        "models/n_link_pendulum_4.kane",
        "models/n_link_pendulum_8.kane",
        "models/n_link_pendulum_16.kane",
        "models/whipple_bicycle.kane",
        "models/planar_knee.kane",
        "tests/fixtures/surface_bead.kane",
    ]);
}
