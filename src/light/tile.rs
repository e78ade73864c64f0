//! `pcbend assemble`: writes an assembly file (`pcbend-assembly-1`) of N copies of one tile
//! rotated about an axis ([`crate::ledmap::ring`]), which `pcbend light` then lights as one
//! object. The assembly is loaded in memory before it is written (so a bad tile writes
//! nothing) and the summary says how the copies join.

use glam::DVec3;
use std::path::{Component, Path, PathBuf};

use super::LightError;
use super::map::LedMap;
use crate::error::exit;
use crate::ledmap::object;
use crate::ledmap::ring::{self, Channels, RingOptions};

/// Command line of `pcbend assemble`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Write an assembly of N copies of a tile's LED map rotated about an axis, for `pcbend light`",
    after_help = "The copies are turned --angle degrees apart (right-handed about --axis). Without \
                  --centre the axis's line is found from the tile's boundary loops: the one where \
                  a loop of each copy lies on a loop of the next (0.01 mm)."
)]
pub struct AssembleArgs {
    /// The tile's LED map (`<board>.leds.json`).
    pub map: PathBuf,
    /// Number of copies.
    #[arg(long, value_name = "N")]
    pub copies: usize,
    /// Rotation axis: x, y, z (or -x, -y, -z) or a direction X,Y,Z.
    #[arg(long, value_parser = parse_axis, allow_hyphen_values = true)]
    pub axis: DVec3,
    /// A point on the axis, X,Y,Z in mm. Default: found from the tile's boundary loops.
    #[arg(long, alias = "center", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub centre: Option<DVec3>,
    /// Degrees between neighbouring copies. Default 360 / copies.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub angle: Option<f64>,
    /// The assembly file to write (e.g. `torus.assembly.json`).
    #[arg(short, long, value_name = "ASSEMBLY.json")]
    pub output: PathBuf,
    /// Controller output of each copy's chain: per-copy (copy k on channel k, driven in
    /// parallel) or one (all daisy-chained on channel 0).
    #[arg(long, value_enum, default_value_t = Channels::PerCopy)]
    pub channels: Channels,
}

fn parse_triple(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected X,Y,Z (three numbers), got {s:?}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("expected X,Y,Z (three finite numbers), got {s:?}")),
    }
}

fn parse_axis(s: &str) -> Result<DVec3, String> {
    let (sign, name) = match s.strip_prefix('-') {
        Some(rest) if !rest.contains(',') => (-1.0, rest),
        _ => (1.0, s),
    };
    let v = match name.to_ascii_lowercase().as_str() {
        "x" => DVec3::X,
        "y" => DVec3::Y,
        "z" => DVec3::Z,
        _ => {
            return parse_triple(s).and_then(|v| {
                if v.length() > 1e-12 {
                    Ok(v)
                } else {
                    Err(format!("the axis {s:?} has no direction"))
                }
            });
        }
    };
    Ok(sign * v)
}

fn parse_point(s: &str) -> Result<DVec3, String> {
    parse_triple(s)
}

/// `path` made absolute and lexically clean (`.` and `..` resolved), with its longest
/// existing ancestor canonicalised (as the map's own path is), so a folder still to be
/// created works too.
fn absolute(path: &Path) -> std::io::Result<PathBuf> {
    let mut clean = PathBuf::new();
    for c in std::path::absolute(path)?.components() {
        match c {
            Component::ParentDir => {
                clean.pop();
            }
            Component::CurDir => {}
            c => clean.push(c.as_os_str()),
        }
    }
    let mut existing = clean.as_path();
    let mut rest = Vec::new();
    while !existing.exists() {
        match (existing.file_name(), existing.parent()) {
            (Some(n), Some(p)) => {
                rest.push(n);
                existing = p;
            }
            _ => break,
        }
    }
    let mut out = existing
        .canonicalize()
        .unwrap_or_else(|_| existing.to_path_buf());
    for n in rest.into_iter().rev() {
        out.push(n);
    }
    Ok(out)
}

/// `target` as a path relative to the folder `dir` (both absolute and clean).
fn relative(target: &Path, dir: &Path) -> PathBuf {
    let t: Vec<Component> = target.components().collect();
    let d: Vec<Component> = dir.components().collect();
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// Runs `pcbend assemble`, printing the summary or the error; returns the exit code.
pub fn run_args(a: &AssembleArgs) -> i32 {
    match run(a) {
        Ok(summary) => {
            println!("{summary}");
            exit::OK
        }
        Err(e) => {
            eprintln!("pcbend assemble: {e}");
            e.exit_code()
        }
    }
}

fn fmt3(v: DVec3) -> String {
    let n = |x: f64| {
        let s = format!("{:.4}", crate::geom::round_nm(x));
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    format!("({}, {}, {})", n(v.x), n(v.y), n(v.z))
}

/// Builds, checks and writes the assembly; returns the summary.
pub fn run(a: &AssembleArgs) -> Result<String, LightError> {
    let input = |msg: String| LightError::Input {
        path: a.map.display().to_string(),
        msg,
    };
    let text = std::fs::read(&a.map).map_err(|e| input(e.to_string()))?;
    if object::is_assembly(&String::from_utf8_lossy(&text)) {
        return Err(input(
            "this is an assembly: pass the LED map of one tile (NAME.leds.json)".into(),
        ));
    }
    let tile = LedMap::load(&a.map)?;
    let map_abs = absolute(&a.map).map_err(|e| input(e.to_string()))?;
    let out_abs = absolute(&a.output).map_err(|e| LightError::Output {
        path: a.output.display().to_string(),
        msg: e.to_string(),
    })?;
    let out_dir = out_abs.parent().unwrap_or(Path::new("/"));
    let rel = relative(&map_abs, out_dir);
    let opts = RingOptions {
        copies: a.copies,
        axis: a.axis,
        angle_deg: a.angle,
        centre: a.centre,
        channels: a.channels,
    };
    let r = ring::ring(&rel.to_string_lossy(), &tile.mesh, &opts).map_err(LightError::Usage)?;
    // the assembly as `pcbend light` will see it, before anything is written (its folder
    // may not exist yet: the parts are read through the map's absolute path)
    let mut at_map = r.file.clone();
    for p in &mut at_map.parts {
        p.map = map_abs.to_string_lossy().into_owned();
    }
    let whole = LedMap::from_assembly(&at_map, Path::new("")).map_err(|e| match e {
        LightError::Input { msg, .. } => LightError::Input {
            path: a.output.display().to_string(),
            msg,
        },
        other => other,
    })?;
    let out_err = |msg: String| LightError::Output {
        path: a.output.display().to_string(),
        msg,
    };
    let text = r.file.json().map_err(|e| out_err(e.to_string()))?;
    crate::output::write_one(&a.output, text.into_bytes()).map_err(|e| out_err(e.to_string()))?;
    let mut s = format!(
        "pcbend assemble: {} copies of {}, {}° apart about {} through {}{}\n",
        a.copies,
        a.map.display(),
        crate::geom::round_nm(r.angle_deg),
        fmt3(r.axis),
        fmt3(r.centre),
        if r.centre_found {
            " (found from the tile's boundary loops)"
        } else {
            ""
        }
    );
    s += &match r.seam {
        Some(seam) => format!(
            "  joins: boundary loop {} of each copy lies on loop {} of the previous within {:.4} mm ({} seams{})\n",
            seam.from,
            seam.to,
            seam.gap_mm,
            r.seams,
            if r.seams == a.copies {
                ", a closed ring"
            } else {
                ""
            }
        ),
        None => format!(
            "  joins: none (no boundary loop of a copy lies on one of the next within {} mm; the tile has {} boundary loops)\n",
            object::SEAM_TOLERANCE_MM,
            r.loops.len()
        ),
    };
    let channels = (whole.parts.iter().map(|p| p.channel))
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    s += &format!(
        "  {} LEDs in one sequence ({} per copy) on {} channel(s); current limit {}\n",
        whole.len(),
        tile.len(),
        channels,
        match whole.limit_a {
            Some(l) => format!("{l:.2} A (the copies' limits added up)"),
            None => "none (the tile's map has no power budget)".into(),
        }
    );
    let open = ring::boundary_loops(&whole.mesh).len();
    s += &format!(
        "  union mesh: {} vertices, {} faces, {}\n",
        whole.mesh.vertices.len(),
        whole.mesh.faces.len(),
        if open == 0 {
            "closed".to_string()
        } else {
            format!("{open} boundary loops")
        }
    );
    s += &format!("  wrote {}", a.output.display());
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_points_and_relative_paths() {
        assert_eq!(parse_axis("z").unwrap(), DVec3::Z);
        assert_eq!(parse_axis("-Y").unwrap(), DVec3::NEG_Y);
        assert_eq!(parse_axis("1,0,-1").unwrap(), DVec3::new(1.0, 0.0, -1.0));
        assert!(parse_axis("0,0,0").is_err());
        assert!(parse_axis("w").is_err());
        assert_eq!(
            parse_point("-1.5, 2,3").unwrap(),
            DVec3::new(-1.5, 2.0, 3.0)
        );
        assert!(parse_point("1,2").is_err());
        assert!(parse_point("1,2,nan").is_err());
        assert_eq!(
            relative(Path::new("/a/b/t.json"), Path::new("/a/b")),
            PathBuf::from("t.json")
        );
        assert_eq!(
            relative(Path::new("/a/b/t.json"), Path::new("/a/c/d")),
            PathBuf::from("../../b/t.json")
        );
        let here = std::env::current_dir().unwrap().canonicalize().unwrap();
        assert_eq!(
            absolute(Path::new("not-yet/../x/y.json")).unwrap(),
            here.join("x/y.json")
        );
    }
}
