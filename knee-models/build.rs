//! Compiles the knee models in `models/` to Rust in `OUT_DIR`.

fn main() {
    kane_codegen::compile::models(&[
        "models/extension.kane",
        "models/extension_normal_angle.kane",
        "models/dkb.kane",
    ]);
}
