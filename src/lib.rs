//! # pcbend
//!
//! Turns a triangle mesh into a foldable printed circuit board (the method of *PCBend*,
//! SIGGRAPH 2023): the mesh is unfolded into flat patches joined by kerf hinges that let
//! 0.6 mm FR4 bend, the triangles are trimmed so the folded board lands on a chamfered
//! 3D-printed support, and the result is written as a KiCad board.
//!
//! ```text
//!                       Config.rules: one DesignRules per run, read by every stage marked (R)
//! mesh::load ──► Mesh ──► unfold::unfold (R) ──► Sheet ──┬──► foldback::check, slabs::check (R)  (proofs)
//!                 │                                       ├──► outline::build_board (patch_outline per patch) ──► Board (Edge.Cuts)
//!                 │                                       └──► feeds::choose (--outputs) ──► Feeds ──► circuit::chain::plan (R) ──► FaceTask per face
//!                 │     circuit::solve::layout_face (R): place ─► order ─► verify ──► FaceLayout
//!                 │     circuit::emit (R) ──► footprints, tracks, vias, hinge copper, pours ──► Board; Led ──► power::analyse (R, nodal)
//!                 │     diffuser::build (Sheet, FaceLayouts, part heights, board thickness) ──► Diffuser (STL; parts laid flat, --max-print)
//!                 ├──► guide::{face_labels, pockets} ─► support::build_assembly_support ──► Support (TriMesh STL) ─► support::parts::cut_to_fit (--max-print: split, pins)
//!                 └──► ledmap::build (with Sheet, Led) ──► LedMapFile (json, csv)
//! Board ──► fill::fill_zones (R) ──► patches::split (one Board per patch) ──► panel::build (R, --panel) ──► kicad::board_files (R) ──┐
//! TriMesh, LedMapFile, svg, gltf::glb (--glb) ────────────────────────────────────────────────────────────────────────────────────┴──► output::write_all ──► kicad::cli (--drc) ──► fab (R, --fab; guide::fold_order)
//!                the same files in memory (run_in_memory) ──► web/ (pcbend.wasm, no `cli` feature): the page's zip (zip), fab's BOM/CPL/notes
//! NAME.leds.json ──► light (pcbend light: shaders, previews, DDP/serial, map exports); pcbend assemble (light::tile) ──► assembly file
//! ```
//!
//! Each stage is a plain function from immutable input to plain data; [`run`]
//! strings them together for the CLI. `docs/ARCHITECTURE.md` has the same picture, the data
//! between the stages, who owns what, and where to add an output or a module type.

#![warn(unreachable_pub)]

// Every stage is private to the crate; what a program embedding pcbend uses is re-exported
// below, and `light` (the light-programming library behind `pcbend light`) keeps its own
// surface in `light/mod.rs`.
mod board;
mod circuit;
mod clock;
mod diffuser;
mod error;
mod fab;
mod feeds;
mod fill;
mod fmath;
mod foldback;
mod geom;
mod gltf;
mod grid;
mod guide;
mod hinge;
mod kicad;
mod ledmap;
#[cfg(feature = "cli")]
pub mod light;
mod mesh;
mod outline;
mod output;
mod panel;
mod patches;
mod path;
mod pipeline;
mod power;
mod report;
mod rules;
mod slabs;
mod support;
mod svg;
mod testmesh;
mod unfold;
mod zip;

/// Placer and router effort, seed and threads.
pub use circuit::solve::SolveOptions;
/// The 3D-printed diffuser.
pub use diffuser::DiffuserOptions;
/// A run's typed failure; `exit` holds the CLI's documented exit codes.
pub use error::{Error, exit};
/// Running `kicad-cli` (DRC) and reading its JSON report.
pub use kicad::cli::DrcSummary;
/// Read an OBJ, OFF or STL mesh in mm; a `Mesh` is validated (manifold, non-degenerate).
pub use mesh::{Loaded, Mesh, load as load_mesh};
/// The whole run (`run`), or its first stages for tools that stop early (`design`, `circuit`).
pub use pipeline::{
    Circuit, Config, Design, InMemory, Outputs, circuit, design, run, run_in_memory,
};

/// A ZIP archive of `(name, bytes)` entries, deflated (the web page's download).
pub fn zip_archive(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    zip::archive(entries, true)
}
/// What a run measured: the `--report` JSON as data.
pub use report::Report;
/// The fab's rule set every stage reads (`--rules jlcpcb|pcbway|FILE.json`).
pub use rules::{DesignRules, RulesError};
/// The 3D-printed support the board folds onto, and the triangle mesh type of printed parts.
pub use support::{Joint, Orientation, PrintVolume, SupportOptions, TriMesh};
/// How the mesh is cut into patches and hinges.
pub use unfold::{Heuristic, MaxBoard, UnfoldOptions};

/// Internal stages reached by pcbend's own integration tests and benchmarks. Not a stable
/// interface: nothing here is promised to a library user.
#[doc(hidden)]
pub mod testing {
    pub use crate::testmesh::*;
    pub use crate::unfold::unfold;
    pub mod board {
        pub use crate::board::PlacedFootprint;
    }
    pub mod circuit {
        pub use crate::circuit::{module, order::Item, place};
    }
    pub mod foldback {
        pub use crate::foldback::{check, tolerance};
    }
    pub mod slabs {
        pub use crate::slabs::check;
    }
    pub mod geom {
        pub use crate::geom::*;
    }
    pub mod hinge {
        pub use crate::hinge::HingeKind;
    }
    pub mod mesh {
        pub use crate::mesh::{Crossing, Near, closest_facing, first_crossing};
    }
    pub mod kicad {
        pub use crate::kicad::cli::{find, parse_report};
        pub use crate::kicad::footprint;
        pub use crate::kicad::write::board_text;
    }
    pub mod ledmap {
        #[cfg(feature = "cli")]
        pub use crate::ledmap::ring::boundary_loops;
        pub use crate::ledmap::{build, json, object};
    }
    pub mod power {
        pub use crate::power::nodal::{NodeIn, Solved, solve};
    }
    pub mod pipeline {
        pub use crate::pipeline::{build_board, build_diffuser, compute, load_module, orient_open};
    }
    pub mod support {
        pub use crate::support::print::{CLEARANCE, ENGRAVE_DEPTH};
        pub use crate::support::{SupportHinge, build_support, stl_bytes_titled};
    }
}
