//! Systems shared by the tests and the example (each test binary uses some of them).

#[allow(dead_code)]
pub mod linear;
#[allow(dead_code)]
pub mod oscillator;
