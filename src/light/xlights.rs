//! xLights 3D custom model (`.xmodel`): the object's LEDs on a node grid, for sequencing in
//! xLights (where many LED-show makers work).
//!
//! The format, as xLights' own code reads it (repository `xLightsSequencer/xLights`):
//! - `xLights/XmlSerializer/XmlSerializeFunctions.cpp`, `LoadCustomModelFromXml` and
//!   `ParseCustomModel`: the root element is `custommodel`; width from `parm1` (newer
//!   versions first try `CustomWidth`, then fall back to `parm1`), height from `parm2`
//!   (`CustomHeight`, then `parm2`), layers from `Depth`; the grid is the `CustomModel`
//!   attribute, layers separated by `|`, rows by `;`, cells by `,`; a cell is empty or a
//!   1-based node number.
//! - `xLights/XmlSerializer/XmlDeserializingModelFactory.cpp`, `DeserializeCustom` and
//!   `DeserializeCommonModelAttributes`: `StringType` (default "RGB Nodes"), `PixelSize`,
//!   `Antialias`, `Transparency`, `ModelBrightness`, `NodeNames`, `StrandNames`, `name`.
//! - `xLights/models/CustomModel.cpp`, `CustomModel::InitCustomMatrix`: where a cell lands in
//!   xLights' 3D space: `screenX = col − width/2` (column 0 on the left), `screenY = height −
//!   row − 1 − height/2` (row 0 at the top), `screenZ = depth − layer − 1 − depth/2` (layer 0
//!   nearest the viewer, xLights' +Z); node `n` is channel block `n − 1`, so node numbers are
//!   the chain order.
//! - `SourceVersion` (the xLights version that wrote a file) is read but unused by xLights'
//!   importers; pcbend is not xLights and claims no version, so it is left out.
//!
//! Axes: pcbend's front view looks along +Y with Z up (see [`super::View`]), so xLights' X is
//! pcbend's x, xLights' Y (up) is pcbend's z, and xLights' +Z (towards the viewer) is pcbend's
//! −y: columns follow x, rows run from the highest z down, layers from the lowest y back.

use super::LightError;
use super::map::LedMap;
use std::fmt::Write as _;
use std::path::Path;

/// Largest grid side pcbend writes. xLights' own check (`CustomModel::CheckModelSettings`,
/// `PERFORMANCE_IMPACT_SIZE 300`) warns that a custom model more than 300 cells on a side
/// "may impact xLights render performance"; 200 stays under it.
pub const XMODEL_MAX_SIDE: usize = 200;

/// An LED map quantised to xLights' node grid: one cell per LED, in chain order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeGrid {
    /// Columns (`parm1`).
    pub width: usize,
    /// Rows (`parm2`).
    pub height: usize,
    /// Layers (`Depth`).
    pub depth: usize,
    /// Per LED in chain order, its cell `(layer, row, column)`.
    pub cells: Vec<(usize, usize, usize)>,
}

/// Why a map cannot become an xLights model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum XModelError {
    #[error("the map has no LEDs")]
    Empty,
    #[error(
        "LEDs {a} and {b} share a cell even on a {max}-cell grid (xLights' size limit): they are too close together relative to the object's size"
    )]
    TooClose { a: usize, b: usize, max: usize },
}

/// The smallest uniform grid (the same pitch on every axis, so the model keeps the object's
/// proportions) of at most `max_side` cells per axis in which no two LEDs share a cell.
/// Positions map to cells by rounding `(v − min) / pitch`, so cell indices are monotone in
/// each coordinate (a larger x never gets a smaller column). Grids are tried from 1 cell on
/// the longest axis upwards; the first collision-free one wins.
pub fn quantise(map: &LedMap, max_side: usize) -> Result<NodeGrid, XModelError> {
    if map.is_empty() {
        return Err(XModelError::Empty);
    }
    let mut last_clash = (0, 0);
    for n in 1..=max_side.max(1) {
        let grid = grid_of(map, n);
        match grid.clash() {
            None => return Ok(grid),
            Some(c) => last_clash = c,
        }
    }
    Err(XModelError::TooClose {
        a: last_clash.0,
        b: last_clash.1,
        max: max_side,
    })
}

/// The map's LEDs on the grid whose longest axis has `n` cells (cells may be shared).
pub fn grid_of(map: &LedMap, n: usize) -> NodeGrid {
    let pts: Vec<[f64; 3]> = map.leds.iter().map(|l| l.position).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &pts {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(0.0));
    let longest = ext.iter().copied().fold(0.0, f64::max);
    let pitch = if n > 1 && longest > 0.0 {
        longest / (n - 1) as f64
    } else {
        f64::INFINITY
    };
    let steps = |v: f64| -> usize {
        if pitch.is_finite() {
            (v / pitch).round() as usize
        } else {
            0
        }
    };
    // pcbend x → columns, z → rows (top first), y → layers (front first)
    let (width, layers, height) = (steps(ext[0]) + 1, steps(ext[1]) + 1, steps(ext[2]) + 1);
    let cells = pts
        .iter()
        .map(|p| {
            let col = steps(p[0] - lo[0]).min(width - 1);
            let layer = steps(p[1] - lo[1]).min(layers - 1);
            let row = height - 1 - steps(p[2] - lo[2]).min(height - 1);
            (layer, row, col)
        })
        .collect();
    NodeGrid {
        width,
        height,
        depth: layers,
        cells,
    }
}

impl NodeGrid {
    /// The first two LEDs (chain indices) that share a cell, if any.
    pub fn clash(&self) -> Option<(usize, usize)> {
        let mut sorted: Vec<((usize, usize, usize), usize)> =
            self.cells.iter().copied().zip(0..).collect();
        sorted.sort();
        sorted
            .windows(2)
            .find(|w| w[0].0 == w[1].0)
            .map(|w| (w[0].1, w[1].1))
    }

    /// Cells on the longest axis.
    pub fn side(&self) -> usize {
        self.width.max(self.height).max(self.depth)
    }
}

/// The `CustomModel` attribute: layers `|`, rows `;`, cells `,`; node numbers 1-based in
/// chain order, empty cells empty.
pub fn custom_model_data(grid: &NodeGrid) -> String {
    let (w, h, d) = (grid.width, grid.height, grid.depth);
    let mut node = vec![0usize; w * h * d];
    for (i, &(l, r, c)) in grid.cells.iter().enumerate() {
        node[(l * h + r) * w + c] = i + 1;
    }
    let mut s = String::with_capacity(w * h * d + 8 * grid.cells.len());
    for l in 0..d {
        if l > 0 {
            s.push('|');
        }
        for r in 0..h {
            if r > 0 {
                s.push(';');
            }
            for c in 0..w {
                if c > 0 {
                    s.push(',');
                }
                let n = node[(l * h + r) * w + c];
                if n > 0 {
                    let _ = write!(s, "{n}");
                }
            }
        }
    }
    s
}

fn xml_attr(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '&' => "&amp;".to_string(),
            '<' => "&lt;".to_string(),
            '>' => "&gt;".to_string(),
            '"' => "&quot;".to_string(),
            '\'' => "&apos;".to_string(),
            c if (c as u32) < 0x20 => " ".to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// The `.xmodel` file of a quantised map, named `name` in xLights. Display settings are
/// xLights' defaults for a new custom model (RGB nodes, pixel size 2, smooth pixels, opaque,
/// full brightness).
pub fn xmodel_xml(grid: &NodeGrid, name: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<custommodel \nname=\"{}\" parm1=\"{}\" parm2=\"{}\" Depth=\"{}\" StringType=\"RGB Nodes\" Transparency=\"0\" PixelSize=\"2\" ModelBrightness=\"\" Antialias=\"1\" StrandNames=\"\" NodeNames=\"\" CustomModel=\"{}\" >\n</custommodel>\n",
        xml_attr(name),
        grid.width,
        grid.height,
        grid.depth,
        custom_model_data(grid)
    )
}

/// The map as an xLights 3D custom model ([`quantise`] with [`XMODEL_MAX_SIDE`], then
/// [`xmodel_xml`]).
pub fn xlights_xmodel(map: &LedMap, name: &str) -> Result<(NodeGrid, String), XModelError> {
    let grid = quantise(map, XMODEL_MAX_SIDE)?;
    let xml = xmodel_xml(&grid, name);
    Ok((grid, xml))
}

/// `--export-xlights`: writes the map as an xLights custom model named `name`; an error
/// (exit 6) naming the file when the map has no grid.
pub fn write_xmodel(map: &LedMap, name: &str, out: &Path) -> Result<NodeGrid, LightError> {
    let (grid, xml) = xlights_xmodel(map, name).map_err(|e| LightError::Output {
        path: out.display().to_string(),
        msg: format!("cannot make an xLights model: {e}"),
    })?;
    super::write_file(out, xml.as_bytes())?;
    eprintln!(
        "pcbend light: wrote {}: xLights custom model, {} nodes on a {}x{}x{} grid (width x height x depth)",
        out.display(),
        grid.cells.len(),
        grid.width,
        grid.height,
        grid.depth
    );
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::{MapLed, MapMesh};

    fn map_of(points: &[[f64; 3]]) -> LedMap {
        let leds = points
            .iter()
            .enumerate()
            .map(|(i, &p)| MapLed {
                index: i,
                position: p,
                normal: [0.0, 0.0, 1.0],
                ..MapLed::default()
            })
            .collect();
        LedMap::from_parts(leds, MapMesh::default(), "GRB".into()).unwrap()
    }

    #[test]
    fn three_leds_on_a_two_cell_grid() {
        // x → column, z → row (top first); LED 3 is above LED 1
        let map = map_of(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 0.0, 10.0]]);
        let g = quantise(&map, XMODEL_MAX_SIDE).unwrap();
        assert_eq!((g.width, g.height, g.depth), (2, 2, 1));
        assert_eq!(g.cells, vec![(0, 1, 0), (0, 1, 1), (0, 0, 0)]);
        assert_eq!(custom_model_data(&g), "3,;1,2");
    }

    #[test]
    fn depth_follows_y_front_layer_first() {
        // xLights' layer 0 is nearest the viewer (+Z), which is pcbend's −y
        let map = map_of(&[[0.0, 5.0, 0.0], [0.0, -5.0, 0.0]]);
        let g = quantise(&map, XMODEL_MAX_SIDE).unwrap();
        assert_eq!((g.width, g.height, g.depth), (1, 1, 2));
        assert_eq!(g.cells, vec![(1, 0, 0), (0, 0, 0)]);
        assert_eq!(custom_model_data(&g), "2|1");
    }

    #[test]
    fn coincident_leds_and_empty_maps_are_errors() {
        let map = map_of(&[[1.0, 2.0, 3.0], [4.0, 4.0, 4.0], [1.0, 2.0, 3.0]]);
        assert_eq!(
            quantise(&map, XMODEL_MAX_SIDE),
            Err(XModelError::TooClose {
                a: 0,
                b: 2,
                max: XMODEL_MAX_SIDE
            })
        );
        assert_eq!(quantise(&map_of(&[]), 10), Err(XModelError::Empty));
        let one = quantise(&map_of(&[[3.0, 3.0, 3.0]]), 10).unwrap();
        assert_eq!((one.width, one.height, one.depth), (1, 1, 1));
    }

    #[test]
    fn names_are_escaped() {
        let g = quantise(&map_of(&[[0.0; 3]]), 4).unwrap();
        let xml = xmodel_xml(&g, "a<b>&\"c\"");
        assert!(
            xml.contains("name=\"a&lt;b&gt;&amp;&quot;c&quot;\""),
            "{xml}"
        );
        assert!(xml.contains("CustomModel=\"1\""));
    }
}
