//! Compiles the example gallery to Rust, so that the end-to-end tests run
//! the generated code against the interpreter. (The 16- and 32-link chains
//! are left out to keep the build short; `kane gen` emits them. The planar
//! knee waits for generated host-function traits.)

fn main() {
    kane_codegen::compile::models(&[
        "models/pendulum.kane",
        "models/double_pendulum.kane",
        "models/spherical_pendulum.kane",
        "models/rolling_disk.kane",
        "models/n_link_pendulum_4.kane",
        "models/n_link_pendulum_8.kane",
        "models/whipple_bicycle.kane",
    ]);
}
