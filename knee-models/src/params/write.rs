//! Replacing a parameter file without ever leaving half of one.

pub use kane_runtime::fs::replace_file;
