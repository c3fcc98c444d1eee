//! Build-script integration: `.kane` files to generated Rust in `OUT_DIR`.
//!
//! In `build.rs`:
//!
//! ```no_run
//! kane_codegen::compile::models(&["models/pendulum.kane"]);
//! ```
//!
//! and in the crate, `pub mod pendulum { include!(concat!(env!("OUT_DIR"),
//! "/pendulum.rs")); }`; the generated code depends on `kane-runtime`.

use crate::emit::emit;
use crate::model::build;
use std::path::{Path, PathBuf};

/// Compiles one model: checks it, forms its equations and emits the Rust
/// module and the readable listing. Returns the module's source, the
/// listing, and every file read (for `rerun-if-changed`); on error, the
/// rendered diagnostics.
pub fn model(path: &Path) -> Result<(String, String, Vec<PathBuf>), String> {
    let checked = kane_dsl::check_file(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let files: Vec<PathBuf> = checked.sources.files().map(|(_, f)| f.path.clone()).collect();
    if checked.errors().next().is_some() {
        return Err(checked.render());
    }
    let m = checked.model.as_ref().expect("no errors");
    let built = build(m).map_err(|d| kane_dsl::render_all(&[*d], &checked.sources))?;
    let code = emit(&built, &checked.sources).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((code, format!("model {}\n\n{}", built.name, built.equations), files))
}

/// For `build.rs`: compiles each model to `OUT_DIR/NAME.rs` (and its
/// listing to `OUT_DIR/NAME.eom.txt`), asks Cargo to rerun when any file
/// read changes, and on an error prints the diagnostics and fails the build.
/// Each model is derived in its own [`crate::scoped`] arena, so that one
/// model's expressions do not stay in memory while the next is derived.
pub fn models<P: AsRef<Path>>(paths: &[P]) {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR is set by Cargo for build scripts"));
    let mut failed = false;
    for p in paths {
        let path = p.as_ref().to_owned();
        println!("cargo:rerun-if-changed={}", path.display());
        match crate::scoped(|| model(&path)) {
            Ok((code, listing, files)) => {
                for f in files {
                    println!("cargo:rerun-if-changed={}", f.display());
                }
                let stem = path
                    .file_stem()
                    .map_or("model".into(), |s| s.to_string_lossy().into_owned());
                let write = |name: String, text: &str| {
                    std::fs::write(out.join(&name), text).unwrap_or_else(|e| panic!("cannot write {name}: {e}"))
                };
                write(format!("{stem}.rs"), &code);
                write(format!("{stem}.eom.txt"), &listing);
            }
            Err(diagnostics) => {
                eprintln!("{diagnostics}");
                failed = true;
            }
        }
    }
    if failed {
        std::process::exit(1);
    }
}
