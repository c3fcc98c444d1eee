//! What the integrators and the simulation driver step: a state of `f64`
//! components, an array for a generated model, a vector for a model whose
//! sizes are known only when its file is read.

/// A state vector: cloned for each stage, read and written as a slice.
pub trait State: Clone + AsRef<[f64]> + AsMut<[f64]> {}

impl<T: Clone + AsRef<[f64]> + AsMut<[f64]>> State for T {}
