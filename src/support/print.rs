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

/// Alignment pins between the parts of a support cut to fit a printer's bed: pieces of the
/// 1.75 mm filament itself, glued into blind holes on both faces of a joint — the way Ed
/// Nisley joins split prints ("Improved Alignment Pin Hole for Split 3D Prints",
/// softsolder.com, 2013: 1.75 mm pegs in holes at the parting line, 5 mm deep each side).
pub(crate) const PIN_DIAMETER: f64 = 1.75;

/// Pin hole diameter, mm: the pin plus 0.2 mm — printornaut.se, "Fixture" white paper: "a
/// hole inner diameter to a shaft outer diameter, 0.2 mm between the parts is often
/// sufficient" on an Ender 3 — rounded up to 2.0 mm. The hole is a polygon circumscribing
/// this circle, so no flat of it cuts into the pin.
pub(crate) const PIN_HOLE: f64 = 2.0;

/// Depth of each pin hole, mm (softsolder.com, as above: 5 mm).
pub(crate) const PIN_DEPTH: f64 = 5.0;

/// Length to cut each pin, mm: 0.5 mm shorter than both holes together, so the faces close
/// over a pin that went in a little crooked or on a drop of glue.
pub(crate) const PIN_LENGTH: f64 = 2.0 * PIN_DEPTH - 0.5;

/// Room kept clear along every edge of the bed, mm. PrusaSlicer 2.5's arrange refuses a
/// part that spans the bed to within a fraction of a millimetre (measured here: a 249.7 mm
/// wide dome part did not fit its 250 mm bed, 249.5 mm did), and a skirt or brim wants a
/// little more; 1 mm each side.
pub(crate) const BED_MARGIN: f64 = 1.0;
