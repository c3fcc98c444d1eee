//! The language's resource limits, so that no file, however small or
//! malformed, can exhaust the stack, memory or time. Each is reported as
//! an error at the place it is exceeded; docs/kane-language.md lists them.

/// Deepest nesting, counted over brackets, calls, indices, unary `-`, the
/// exponent of `^`, `.x` and enclosing `for` loops. Every level is a few
/// stack frames in the parser, the checker and the equation builder; 256
/// is far beyond any real model and far below what an 8 MiB stack holds
/// (like rustc's `recursion_limit`, for the same reason).
pub const MAX_NESTING: usize = 256;

/// Largest family (`q{1:10000}`) and longest single loop.
pub const MAX_FAMILY: i64 = 10_000;

/// Loop iterations in a whole model, all loops (nested ones too) together:
/// the per-loop limit alone lets two nested loops run 10⁸ times.
pub const MAX_ITERATIONS: u64 = 100_000;

/// Expression nodes and declared names the checker may produce for a
/// whole model, loops unrolled: bounds time and memory (to some tens of
/// MB) when a loop repeats a long expression. A file of the largest size
/// can hold more, but no model written to be read does.
pub const MAX_NODES: u64 = 1_000_000;

/// Distinct errors after which the checker stops: a loop that repeats a
/// wrong declaration would otherwise make one error per name it makes.
pub const MAX_ERRORS: usize = 10_000;

/// Largest model or included file, in bytes.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// Deepest chain of files including files.
pub const MAX_INCLUDE_DEPTH: usize = 64;

/// Diagnostics kept for a model, errors first; one more says how many
/// were dropped. Beyond a screenful they help no one, and each costs a
/// render of its lines (a duplicate far from its first definition, many
/// lines).
pub const MAX_DIAGNOSTICS: usize = 100;
