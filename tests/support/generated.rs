//! `generated!(a, b)` declares modules `a` and `b` holding the code that
//! `build.rs` generated for `models/a.kane` and `models/b.kane`.

macro_rules! generated {
    ($($name:ident),* $(,)?) => {
        $(#[allow(dead_code)]
        mod $name {
            include!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".rs"));
        })*
    };
}
