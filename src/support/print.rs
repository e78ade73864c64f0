//! What an FDM printer can make: the figures the support's engraved labels, pocket and shell
//! are sized by, each with its source. One owner for these numbers: the features read them
//! from here.

/// Clearance per side between the support and what must fit into it (header pins, solder,
/// wires), mm. printparams.com "Designing for real-world fit" (FDM, well-tuned printer,
/// ±0.2 mm accuracy): "Loose / clearance 0.3–0.5 mm per side: cables through holes"; 3D
/// Orchard's fit guide (0.4 mm nozzle): "0.5–0.70 mm for movable and removable parts". The
/// upper end of the loose fit, so the board drops onto the support without forcing.
pub const CLEARANCE: f64 = 0.5;

/// Narrowest engraved stroke, mm: Xometry's "Ultimate Guide to 3D Printed Text" (FDM ABS):
/// "lettering and spacing are clear and crisp down to 0.83 mm letter width"; rounded up.
pub(crate) const MIN_STROKE: f64 = 0.9;

/// Narrowest rib of material left between two engraved strokes, mm: one extrusion line of
/// the common 0.4 mm nozzle (the paper printed on a Creality CR-10S Pro V2, 0.4 mm nozzle);
/// a thinner rib may merge the strokes, which still reads but is not what was drawn.
pub(crate) const MIN_RIB: f64 = 0.45;

/// Depth of the engraved face numbers, mm: three 0.2 mm layers (the usual layer height for
/// a 0.4 mm nozzle), deep enough to see and to feel, shallow enough to leave the wall.
pub const ENGRAVE_DEPTH: f64 = 0.6;

/// Least material between a feature (label stroke, pocket, channel) and the edge of its face
/// region (chamfer, corner, face edge), mm: two 0.4 mm extrusion lines (printparams.com: a
/// 0.4 mm nozzle's minimum wall is 0.8 mm, two perimeters); 1 mm with margin.
pub(crate) const FEATURE_MARGIN: f64 = 1.0;

/// Largest face number height, mm: bigger reads no better and costs triangles.
pub(crate) const MAX_LABEL_HEIGHT: f64 = 10.0;

/// Least wall left behind a groove or pocket floor, mm: printparams.com's minimum wall for a
/// 0.4 mm nozzle, 0.8 mm (two perimeters).
pub(crate) const MIN_WALL: f64 = 0.8;
