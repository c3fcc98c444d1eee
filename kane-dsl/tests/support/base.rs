/// A valid model the test cases append to.
pub const BASE: &str = "model m
constant k = 2 [N/m], l = 1 [m], g = 9.81
coordinate q
speed u
newtonian N
frame A = rotate(N, z, q)
point P = No - l*A.y
particle P mass 1
gravity = -g*N.y
force on P = -k*q*N.x
";

/// The line of the first statement appended to [`BASE`].
#[allow(dead_code)]
pub const LINE: usize = 11;
