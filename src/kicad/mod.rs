//! KiCad output: the `.kicad_pcb` board (KiCad 6 s-expressions, `(version 20211014)`, which
//! KiCad 9 opens), the `.kicad_pro` holding the design rules beside it, and `kicad-cli` runs.

pub(crate) mod cli;
pub mod footprint;
pub(crate) mod sexpr;
pub(crate) mod write;

pub(crate) use write::{board_files, check_board_name};
