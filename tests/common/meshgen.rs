//! Generated test meshes: noisy icospheres, a torus, an open tube, a star — the library's
//! shared test meshes (`pcbend::testing`), so unit and integration tests use one copy.
#![allow(unused_imports)]

pub use pcbend::testing::*;
