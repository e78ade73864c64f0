//! Fabrication package (`--fab DIR`): Gerbers and Excellon drill plotted by KiCad from the
//! board as written (its zones carry pcbend's fills), a zip ready to upload, and the assembly files — JLCPCB BOM and CPL
//! (LCSC part numbers, rotation offsets) and PCBWay's BOM — written from the board model so
//! they match its footprints one to one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::board::{Board, PlacedFootprint};
use crate::kicad::cli::CliError;
use crate::rules::DesignRules;

/// A CPL angle: rounded to the 0.01° the file prints, then into [0, 360) — so a part at
/// 359.999° reads 0.00, never 360.00.
fn cpl_angle(deg: f64) -> String {
    let r = ((deg * 100.0).round() / 100.0).rem_euclid(360.0);
    let r = if r >= 359.995 { 0.0 } else { r };
    format!("{:.2}", r + 0.0)
}

/// The parts of a board: every footprint but those made with the board itself (a panel's
/// fiducials and holes).
fn parts(b: &Board) -> impl Iterator<Item = &PlacedFootprint> {
    b.footprints.iter().filter(|f| !f.bom.board_only)
}

/// The parts an assembly house places: everything but the hand-soldered through-hole parts.
fn assembled(b: &Board) -> impl Iterator<Item = &PlacedFootprint> {
    parts(b).filter(|f| !f.bom.tht)
}

/// Placement rows in mm, Y up, from the lower-left corner of the board outline: (reference,
/// x, y, KiCad angle, JLC offset).
fn placements(b: &Board) -> Vec<(&str, f64, f64, f64, f64)> {
    let bb = b.bbox();
    assembled(b)
        .map(|f| {
            (
                f.reference.as_str(),
                f.at.x - bb.min.x,
                f.at.y - bb.min.y,
                f.angle,
                f.bom.jlc_rotation,
            )
        })
        .collect()
}

/// JLCPCB BOM: `Comment,Designator,Footprint,LCSC Part #` — one row per part kind, at most
/// 200 designators per row (JLC's limit). Hand-soldered THT parts are left out.
pub(crate) fn jlc_bom(b: &Board) -> String {
    let mut groups: BTreeMap<(String, String, String), Vec<String>> = BTreeMap::new();
    for f in assembled(b) {
        groups
            .entry((f.value.clone(), f.footprint.clone(), f.bom.lcsc.clone()))
            .or_default()
            .push(f.reference.clone());
    }
    let mut s = String::from("Comment,Designator,Footprint,LCSC Part #\n");
    for ((value, fp, lcsc), refs) in groups {
        for chunk in refs.chunks(200) {
            s += &format!("\"{value}\",\"{}\",\"{fp}\",\"{lcsc}\"\n", chunk.join(","));
        }
    }
    s
}

/// JLCPCB CPL: `Designator,Mid X,Mid Y,Layer,Rotation` in mm, Y up, from the lower-left
/// corner of the board outline; the rotation adds each part's JLC offset (module data).
pub(crate) fn jlc_cpl(b: &Board) -> String {
    let mut s = String::from("Designator,Mid X,Mid Y,Layer,Rotation\n");
    for (r, x, y, a, off) in placements(b) {
        s += &format!("{r},{x:.4},{y:.4},Top,{}\n", cpl_angle(a + off));
    }
    s
}

/// PCBWay centroid file: `Designator,Mid X,Mid Y,Layer,Rotation`, KiCad's own angles (PCBWay
/// reads them against the footprint and the assembly drawing, not against a reel model).
pub(crate) fn pcbway_cpl(b: &Board) -> String {
    let mut s = String::from("Designator,Mid X,Mid Y,Layer,Rotation\n");
    for (r, x, y, a, _) in placements(b) {
        s += &format!("{r},{x:.4},{y:.4},Top,{}\n", cpl_angle(a));
    }
    s
}

/// PCBWay BOM (KiKit's column set).
pub(crate) fn pcbway_bom(b: &Board) -> String {
    let mut groups: BTreeMap<(String, String), Vec<&PlacedFootprint>> = BTreeMap::new();
    for f in parts(b) {
        groups
            .entry((f.value.clone(), f.footprint.clone()))
            .or_default()
            .push(f);
    }
    let mut s = String::from(
        "Item #,Designator,Qty,Manufacturer,Mfg Part #,Description / Value,Footprint,Type,Your Instructions / Notes\n",
    );
    for (i, ((value, fp), parts)) in groups.into_iter().enumerate() {
        let bom = &parts[0].bom;
        let refs: Vec<&str> = parts.iter().map(|f| f.reference.as_str()).collect();
        let (kind, note) = if bom.tht {
            ("thru-hole", "\"hand-solder; do not assemble\"")
        } else {
            ("SMD", "")
        };
        s += &format!(
            "{},\"{}\",{},{},{},\"{} {}\",{fp},{kind},{note}\n",
            i + 1,
            refs.join(","),
            refs.len(),
            bom.manufacturer,
            bom.mpn,
            value,
            bom.description
        );
    }
    s
}

/// The order parameters a maker types into a fab's order form, and what the files assume.
pub(crate) fn order_notes(b: &Board, rules: &DesignRules, stem: &str, assembly: &str) -> String {
    let bb = b.bbox();
    let size = bb.max - bb.min;
    let mut kinds: BTreeMap<(String, String, bool), usize> = BTreeMap::new();
    for f in parts(b) {
        *kinds
            .entry((f.value.clone(), f.bom.mpn.clone(), f.bom.tht))
            .or_default() += 1;
    }
    // closed contours but the outline (a panel's outline is open pieces joined by tabs)
    let closed = (b.edge_cuts.iter()).filter(|p| p.steps.len() > 1 && p.last() == p.start);
    let slots = closed.count().saturating_sub(1);
    let mut s = format!(
        "Order parameters for {name}\n\
         ==========================\n\
         Layers:                 2\n\
         Material:               FR-4\n\
         Board thickness:        {t} mm (the hinges are designed for it: do not change)\n\
         Copper weight:          {oz} oz ({um} um) outer layers\n\
         Board size:             {w:.1} x {h:.1} mm (outline bounding box)\n\
         Min. track / spacing:   {tw} / {cl} mm\n\
         Min. via:               {vd} mm pad, {vh} mm drill\n\
         Min. slot / mill:       {mill} mm (non-plated routed slots in Edge.Cuts: {slots})\n\
         Copper to routed edge:  {edge} mm\n\
         Surface finish:         any (HASL or ENIG); solder mask and silkscreen on both sides\n\
         \n\
         Parts\n\
         -----\n",
        name = b.name,
        t = rules.board_thickness,
        oz = rules.copper_oz(),
        um = (rules.copper_thickness * 1000.0).round(),
        w = size.x,
        h = size.y,
        tw = rules.trace_width,
        cl = rules.clearance,
        vd = rules.via_diameter,
        vh = rules.via_drill,
        mill = rules.mill,
        edge = rules.edge_clearance,
    );
    for ((value, mpn, tht), n) in kinds {
        let how = if tht {
            "through-hole, hand-soldered by the maker (not in the SMT files)"
        } else {
            "SMT, top side"
        };
        s += &format!("{n:>6} x {value} {mpn}: {how}\n");
    }
    s += &format!(
        "\nGerbers and drill: {stem}-gerbers.zip. Assembly files: {stem}-bom-jlcpcb.csv + \
         {stem}-cpl-jlcpcb.csv (JLCPCB), {stem}-bom-pcbway.csv + {stem}-cpl-pcbway.csv \
         (PCBWay); all parts on the top side.\n"
    );
    if !b.wiring.is_empty() {
        s += "\nWiring between boards (one LED chain; the LED map numbers the LEDs in this order)\n\
              ----------------------------------------------------------------------------------\n";
        for w in &b.wiring {
            s += &format!("  {w}\n");
        }
        s += "  Power: each connector's VCC and GND straight to the 5 V supply, GND common to \
              all; do not feed one board through another's pins (each pin is rated for the \
              current of its own board only, see the power budget in the report).\n\n";
    }
    s += "\
          JLCPCB rotations add each part's offset from its module file (WS2812B +180 as in \
          KiBot's table; SK6805-EC15 0, assuming JLC's C2890035 model is drawn like KiCad 9's \
          footprint, pad 1 bottom left): confirm it in JLC's placement preview, where the \
          LED's GND corner mark must sit on the footprint's silkscreen corner mark.\n";
    s += assembly;
    s
}

/// Writes the package; returns the files written.
pub(crate) fn write_package(
    board_path: &Path,
    b: &Board,
    rules: &DesignRules,
    assembly: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, CliError> {
    let fail = |m: String| CliError::Failed {
        path: board_path.to_path_buf(),
        message: m,
    };
    let bin = crate::kicad::cli::find().ok_or(CliError::NotInstalled)?;
    std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    let gerb = dir.join("gerbers");
    std::fs::create_dir_all(&gerb).map_err(|e| fail(e.to_string()))?;
    let run = |args: &[&str]| -> Result<(), CliError> {
        let mut c = std::process::Command::new(&bin);
        if std::env::var_os("HOME").is_none() {
            c.env("HOME", std::env::temp_dir());
        }
        let out = c.args(args).output().map_err(|e| fail(e.to_string()))?;
        if !out.status.success() {
            return Err(fail(String::from_utf8_lossy(&out.stderr).into_owned()));
        }
        Ok(())
    };
    let g = gerb.to_string_lossy().into_owned() + "/";
    // the board as written: its zones carry pcbend's fills
    let f = board_path.to_string_lossy().into_owned();
    run(&[
        "pcb",
        "export",
        "gerbers",
        "-l",
        "F.Cu,B.Cu,F.Paste,F.SilkS,B.SilkS,F.Mask,B.Mask,Edge.Cuts",
        "-o",
        &g,
        &f,
    ])?;
    run(&[
        "pcb",
        "export",
        "drill",
        "--format",
        "excellon",
        "--excellon-separate-th",
        "-o",
        &g,
        &f,
    ])?;
    let mut files: Vec<PathBuf> = std::fs::read_dir(&gerb)
        .map_err(|e| fail(e.to_string()))?
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    let stem0 = board_stem(board_path);
    // only this board's layers: the folder may hold an earlier board's files
    files.retain(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with(&format!("{stem0}-")))
    });
    let zip_entries: Vec<(String, Vec<u8>)> = files
        .iter()
        .filter_map(|p| {
            let name = p.file_name()?.to_string_lossy().into_owned();
            std::fs::read(p).ok().map(|d| (name, d))
        })
        .collect();
    let stem = board_stem(board_path);
    let zip = dir.join(format!("{stem}-gerbers.zip"));
    let mut package: Vec<crate::output::OutFile> =
        vec![(zip, crate::zip::archive(&zip_entries, false))];
    package.extend(assembly_files(board_path, b, rules, assembly, dir));
    // the one atomic writer: the package appears whole or not at all
    crate::output::write_all(&package).map_err(|e| fail(e.to_string()))?;
    let mut out = files.clone();
    out.extend(package.into_iter().map(|(p, _)| p));
    Ok(out)
}

fn board_stem(board_path: &Path) -> String {
    (board_path.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "board".into())
}

/// The package's files written from the board model, no KiCad needed: JLCPCB and PCBWay BOM
/// and CPL, and the order notes.
pub(crate) fn assembly_files(
    board_path: &Path,
    b: &Board,
    rules: &DesignRules,
    assembly: &str,
    dir: &Path,
) -> Vec<crate::output::OutFile> {
    let stem = board_stem(board_path);
    [
        (format!("{stem}-bom-jlcpcb.csv"), jlc_bom(b)),
        (format!("{stem}-cpl-jlcpcb.csv"), jlc_cpl(b)),
        (format!("{stem}-bom-pcbway.csv"), pcbway_bom(b)),
        (format!("{stem}-cpl-pcbway.csv"), pcbway_cpl(b)),
        (
            format!("{stem}-order.txt"),
            order_notes(b, rules, &stem, assembly),
        ),
    ]
    .into_iter()
    .map(|(name, text)| (dir.join(name), text.into_bytes()))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpl_angles_lie_in_0_360() {
        assert_eq!(cpl_angle(359.999), "0.00");
        assert_eq!(cpl_angle(360.0), "0.00");
        assert_eq!(cpl_angle(-0.001), "0.00");
        assert_eq!(cpl_angle(-90.0), "270.00");
        assert_eq!(cpl_angle(540.0), "180.00");
        assert_eq!(cpl_angle(359.99), "359.99");
    }
}
