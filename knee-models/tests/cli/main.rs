//! The `knee` command as a user runs it: arguments, an installed copy, Ctrl-C, comparisons and reports.
//!
//! One test binary for the group, so `cargo test` links it once.

mod arguments;
mod compare;
mod installed;
mod interrupt;
mod report;
