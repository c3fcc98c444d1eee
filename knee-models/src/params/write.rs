//! Rewriting a parameter file: its comments and layout kept, never half of
//! one left.

pub use kane_runtime::fs::replace_file;

use std::path::Path;

/// Reads the TOML file at `path`, lets `edit` change it, and replaces the
/// file with the result; on failure, what went wrong.
pub fn edit_toml(
    path: &Path,
    edit: impl FnOnce(&mut toml_edit::DocumentMut) -> Result<(), String>,
) -> Result<(), String> {
    if super::shipped::is_carried(path) {
        return Err(format!(
            "{} is built into the program: copy it out and name the copy, or give --data DIR",
            path.display()
        ));
    }
    // A shipped file's name under `--data` is that folder's copy.
    let path = &super::shipped::resolve(path);
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| e.to_string())?;
    edit(&mut doc)?;
    replace_file(path, &doc.to_string()).map_err(|e| e.to_string())
}

/// Sets the value `slot` to the number `x`, keeping its comment and spacing.
pub fn set_number(slot: &mut toml_edit::Value, x: f64) {
    let decor = slot.decor().clone();
    *slot = toml_edit::Value::from(x);
    *slot.decor_mut() = decor;
}
