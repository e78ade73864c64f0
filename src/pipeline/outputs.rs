//! The files a run writes (besides the report and the fab package) and the list of boards
//! among them that writing, DRC and the fab packages all go by.

use std::path::{Path, PathBuf};

use crate::board::Board;
use crate::circuit::Led;
use crate::diffuser::Diffuser;
use crate::error::Error;
use crate::output::OutFile;
use crate::support::Support;
use crate::support::parts::PrintPart;

use super::{Config, Design};

/// A board a run writes and its file.
pub(crate) struct WrittenBoard<'a> {
    pub board: &'a Board,
    pub path: PathBuf,
    /// The fab panel (its order notes say so).
    pub panel: bool,
}

/// Every board a run writes, in this order: the combined board, one per patch
/// (`NAME-pK`), the panel (`NAME-panel`). Writing, DRC and the fab packages all go by it.
pub(crate) fn written_boards<'a>(d: &'a Design, cfg: &Config) -> Vec<WrittenBoard<'a>> {
    let mut out = vec![WrittenBoard {
        board: &d.board,
        path: cfg.output.clone(),
        panel: false,
    }];
    out.extend(d.patch_boards.iter().map(|pb| WrittenBoard {
        board: &pb.board,
        path: crate::patches::board_path(&cfg.output, pb.patch),
        panel: false,
    }));
    out.extend(d.panel.iter().map(|p| WrittenBoard {
        board: &p.board,
        path: crate::panel::board_path(&cfg.output),
        panel: true,
    }));
    out
}

/// Every file a run writes besides the report and the fab package, in the order the report
/// lists them: the footprint library (boards with parts), the board and its project, the
/// support STL, the diffuser STL, the LED map, the debugging drawings. They are written
/// together, all or nothing ([`crate::output::write_all`]).
pub(crate) fn files(
    d: &Design,
    cfg: &Config,
    support: Option<&Support>,
    diffuser: Option<&Diffuser>,
    name: &str,
) -> Result<Vec<OutFile>, Error> {
    let leds: &[Led] = d.circuit.as_ref().map_or(&[], |c| &c.leds);
    let mut files = Vec::new();
    if !d.board.footprints.is_empty() {
        let dir = (cfg.output.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        files.extend(crate::kicad::footprint::library_files(dir));
    }
    for w in written_boards(d, cfg) {
        files.extend(crate::kicad::board_files(
            w.board,
            &w.path,
            &cfg.rules,
            &cfg.unfold.hinge,
        )?);
    }
    if let (Some(path), Some(s)) = (&cfg.support, support) {
        let data = crate::support::stl_bytes(&s.mesh, name).map_err(Error::Internal)?;
        files.push((path.clone(), data));
        let parts = s.parts.as_ref().map_or(&[][..], |p| &p.parts[..]);
        files.extend(part_files(path, parts, &format!("pcbend support {name}"))?);
    }
    if let (Some(path), Some(df)) = (&cfg.diffuser, diffuser) {
        let data = crate::support::stl_bytes_titled(&df.mesh, &format!("pcbend diffuser {name}"))
            .map_err(Error::Internal)?;
        files.push((path.clone(), data));
        files.extend(part_files(
            path,
            &df.printed,
            &format!("pcbend diffuser {name}"),
        )?);
    }
    let [j, c] = led_map_paths(cfg);
    let limit = (d.circuit.as_ref())
        .and_then(|c| c.power.as_ref())
        .map(|p| p.report.limit_a);
    let mut map = crate::ledmap::build(&d.mesh, &d.sheet, leds, limit);
    if d.circuit.as_ref().is_some_and(|c| c.feeds.explicit) {
        crate::ledmap::number_channels(&mut map);
    } else {
        crate::ledmap::without_channels(&mut map);
    }
    if !leds.is_empty() {
        let json = crate::ledmap::json(&map)
            .map_err(|e| Error::Internal(format!("the LED map does not serialise: {e}")))?;
        files.push((j, json.into_bytes()));
        files.push((c, crate::ledmap::csv(&map).into_bytes()));
    }
    if let Some(path) = &cfg.glb {
        let object = crate::gltf::Object {
            mesh: &d.mesh,
            sheet: &d.sheet,
            leds: &map,
            package: led_package(cfg)?,
            thickness: cfg.rules.board_thickness,
            support: support.map(|s| &s.mesh),
            diffuser: diffuser.map(|df| &df.mesh),
        };
        files.push((path.clone(), crate::gltf::glb(&object)));
    }
    if let Some(dir) = &cfg.dump_stages {
        let layouts = d.circuit.as_ref().map_or(&[][..], |c| &c.layouts[..]);
        let svg = crate::svg::sheet_svg(&d.sheet, &d.board, &cfg.unfold.hinge, layouts);
        files.push((dir.join(format!("{name}.sheet.svg")), svg.into_bytes()));
    }
    Ok(files)
}

/// The LED package the folded object shows: the LED part's courtyard box and height (a
/// module without them: 1.5 mm square, 0.8 mm high, about an SK6805-EC15's size).
fn led_package(cfg: &Config) -> Result<crate::gltf::Package, Error> {
    use glam::DVec2;
    let mut p = crate::gltf::Package {
        min: DVec2::splat(-0.75),
        max: DVec2::splat(0.75),
        height: 0.8,
    };
    if cfg.outline_only {
        return Ok(p);
    }
    let module = super::load_module(&cfg.module)?;
    if let Some(part) = module.parts.iter().find(|p| p.led.is_some()) {
        if let Some((a, b)) =
            crate::kicad::footprint::get(&part.footprint).and_then(|f| f.courtyard())
        {
            (p.min, p.max) = (a, b);
        }
        if let Some(h) = &part.height {
            p.height = h.mm;
        }
    }
    Ok(p)
}

/// `NAME.leds.json` and `NAME.leds.csv` beside the board.
fn led_map_paths(cfg: &Config) -> [PathBuf; 2] {
    let stem = cfg.output.with_extension("");
    ["json", "csv"].map(|ext| PathBuf::from(format!("{}.leds.{ext}", stem.display())))
}

/// Files an earlier run left that this run's outputs make wrong: the LED map beside a board
/// that has no LEDs now (it would describe LEDs that are not there), and the panel of a run
/// whose `--panel` found no board a frame can hold. They are removed only
/// after the new set is written, so a failed run leaves every earlier file as it was.
pub(crate) fn stale(d: &Design, cfg: &Config) -> Vec<PathBuf> {
    let no_leds = d.circuit.as_ref().is_none_or(|c| c.leds.is_empty());
    let mut out: Vec<PathBuf> = Vec::new();
    if no_leds {
        out.extend(led_map_paths(cfg));
    }
    // --panel asked for and no board fits a frame: an earlier run's panel is not this design's
    if cfg.panel && d.panel.is_none() {
        let p = crate::panel::board_path(&cfg.output);
        out.push(p.with_extension("kicad_pro"));
        out.push(p);
    }
    out.retain(|p| p.exists());
    out
}

/// Where `--max-print`'s parts of the printed file `path` go: `STEM-p1.stl`, `STEM-p2.stl`,
/// … beside it (`--support dome-support.stl` → `dome-support-p1.stl`).
pub(crate) fn part_paths(path: &Path) -> impl Iterator<Item = PathBuf> + '_ {
    let stem = (path.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "part".into());
    (1..).map(move |k| path.with_file_name(format!("{stem}-p{k}.stl")))
}

/// The STL of every part of a printed file cut to fit (`--max-print`), titled `what`.
fn part_files(path: &Path, parts: &[PrintPart], what: &str) -> Result<Vec<OutFile>, Error> {
    (parts.iter().zip(part_paths(path)).enumerate())
        .map(|(k, (part, p))| {
            let title = format!("{what} part {} of {}", k + 1, parts.len());
            let data =
                crate::support::stl_bytes_titled(&part.mesh, &title).map_err(Error::Internal)?;
            Ok((p, data))
        })
        .collect()
}
