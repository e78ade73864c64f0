//! # pcbend
//!
//! Turns a triangle mesh into a foldable printed circuit board (the method of *PCBend*,
//! SIGGRAPH 2023): the mesh is unfolded into flat patches joined by kerf hinges that let
//! 0.6 mm FR4 bend, the triangles are trimmed so the folded board lands on a chamfered
//! 3D-printed support, and the result is written as a KiCad board.
//!
//! ```text
//! mesh::load ──► Mesh ──► unfold::unfold ──► Sheet ──┬──► foldback::check, slabs::check  (proofs)
//!                 │                                   ├──► outline::patch_outline ──► Board (Edge.Cuts)
//!                 │                                   └──► circuit::chain::plan ──► FaceTask per face
//!                 │     circuit::solve::layout_face: place ─► order ─► verify ──► FaceLayout
//!                 │     circuit::assemble ──► footprints, tracks, vias, zones ──► Board, Led ──► power::analyse
//!                 │     diffuser::build (Sheet, FaceLayouts, part heights) ──► TriMesh (diffuser STL)
//!                 ├──► assembly::{face_labels, pockets} ─► support::build_assembly_support ──► Support (TriMesh STL)
//!                 └──► ledmap::build (with Sheet, Led) ──► LedMapFile (json, csv)
//! Board ──► fill::fill_zones (filled_polygons) ──► patches::split (one Board per patch) ──► kicad::board_files ──┐
//! TriMesh, LedMapFile, svg ──────────────────────────────────────────────────────────────────────────────────────┴──► output::write_all ──► kicad::cli (--drc) ──► fab (--fab)
//! NAME.leds.json ──► light (pcbend light: shaders, previews, DDP/serial, map exports)
//! ```
//!
//! Each stage is a plain function from immutable input to plain data; [`pipeline::run`]
//! strings them together for the CLI. `docs/ARCHITECTURE.md` has the same picture, the data
//! between the stages, who owns what, and where to add an output or a module type.

pub mod board;
pub mod circuit;
pub mod diffuser;
pub mod error;
pub(crate) mod fab;
pub mod fill;
pub mod foldback;
pub mod geom;
pub mod guide;
pub mod hinge;
pub mod kicad;
pub mod ledmap;
pub mod light;
pub mod mesh;
pub(crate) mod outline;
pub mod output;
pub mod panel;
pub mod patches;
pub mod path;
pub mod pipeline;
pub mod power;
pub mod report;
pub mod rules;
pub mod slabs;
pub mod support;
pub(crate) mod svg;
#[doc(hidden)]
pub mod testmesh;
pub mod unfold;

pub use error::Error;
