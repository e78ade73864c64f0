//! Circuit synthesis (paper §4): chain planning over the hinge tree, dense module placement
//! per face, ordering and routing of the data line, and verification of the ground plane.

pub mod chain;
pub mod emit;
mod led;
pub mod module;
pub mod order;
pub mod place;
pub mod solve;
pub(crate) mod verify;

pub use led::Led;
