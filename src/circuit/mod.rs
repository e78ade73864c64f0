//! Circuit synthesis (paper §4): chain planning over the hinge tree, dense module placement
//! per face, ordering and routing of the data line, and verification of the ground plane.

pub(crate) mod chain;
pub(crate) mod emit;
mod led;
pub mod module;
pub(crate) mod order;
pub mod place;
pub(crate) mod solve;
pub(crate) mod verify;

pub(crate) use led::Led;
