//! What the integrators and the simulation driver step: a state of `f64`
//! components, an array for a generated model, a vector for a model whose
//! sizes are known only when its file is read.

use nalgebra::{Const, Dyn};

/// A state vector: cloned for each stage, read and written as a slice.
pub trait State: Clone + AsRef<[f64]> + AsMut<[f64]> {}

impl<T: Clone + AsRef<[f64]> + AsMut<[f64]>> State for T {}

/// A state whose size nalgebra's dimension `D` stands for: an array of `N`
/// for `Const<N>`, a vector for `Dyn`. A method with matrices of dimension
/// `D` (the implicit [`crate::integrate::Radau`]) steps only these, so that
/// its array size follows from the state's, and the state's from its.
pub trait SizedState<D>: State {}

impl<const N: usize> SizedState<Const<N>> for [f64; N] {}

impl SizedState<Dyn> for Vec<f64> {}
