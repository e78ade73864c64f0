//! Reading OBJ, OFF and STL (ASCII and binary) files into a validated [`Mesh`].

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;

use super::Mesh;
use super::validate::{MeshError, build};

/// A validated mesh plus human-readable warnings about what was repaired or noticed.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub mesh: Mesh,
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Obj,
    Off,
    Stl,
}

/// Read OBJ (via tobj, polygons triangulated), OFF (ASCII, `#` comments, polygons
/// fan-triangulated) or STL (ASCII or binary, detected by content; coincident vertices
/// welded exactly or within 1e-9 of the bbox diagonal). Every coordinate is multiplied by
/// `scale` (mm per input unit), then the mesh is validated (see [`from_polygons`]).
pub fn load(path: &Path, scale: f64) -> Result<Loaded, MeshError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MeshError::BadScale { scale });
    }
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load_bytes(path, &bytes, scale)
}

/// [`load`] of a file already in memory; `path` names it in messages (and its extension
/// helps tell the format).
pub fn load_bytes(path: &Path, bytes: &[u8], scale: f64) -> Result<Loaded, MeshError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MeshError::BadScale { scale });
    }
    let format = detect(path, bytes).ok_or_else(|| MeshError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let (mut vertices, polygons) = match format {
        Format::Obj => parse_obj(path, bytes)?,
        Format::Off => parse_off(path, bytes)?,
        Format::Stl => parse_stl(path, bytes)?,
    };
    for v in &mut vertices {
        *v *= scale;
    }
    let (vertices, polygons) = if format == Format::Stl {
        weld(vertices, polygons)
    } else {
        (vertices, polygons)
    };
    from_polygons(vertices, polygons)
}

/// Build and validate a mesh from raw vertices and polygons (any number of corners ≥ 3,
/// counter-clockwise seen from outside preferred; orientation is repaired if possible).
pub fn from_polygons(vertices: Vec<DVec3>, polygons: Vec<Vec<usize>>) -> Result<Loaded, MeshError> {
    let (mesh, warnings) = build(vertices, polygons)?;
    Ok(Loaded { mesh, warnings })
}

// ---------------------------------------------------------------------------------------
// Format detection

fn first_token(bytes: &[u8]) -> Option<&str> {
    let text = std::str::from_utf8(&bytes[..bytes.len().min(4096)])
        .or_else(|e| std::str::from_utf8(&bytes[..e.valid_up_to()]))
        .ok()?;
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| !l.is_empty())
        .and_then(|l| l.split_whitespace().next())
}

fn is_off_header(tok: &str) -> bool {
    matches!(
        tok,
        "OFF" | "COFF" | "NOFF" | "CNOFF" | "STOFF" | "STCOFF" | "STNOFF"
    )
}

fn binary_stl_size_matches(bytes: &[u8]) -> bool {
    if bytes.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    84 + 50 * n == bytes.len() as u64
}

fn starts_with_solid(bytes: &[u8]) -> bool {
    let trimmed: &[u8] = match bytes.iter().position(|b| !b.is_ascii_whitespace()) {
        Some(i) => &bytes[i..],
        None => &[],
    };
    trimmed.len() >= 5 && trimmed[..5].eq_ignore_ascii_case(b"solid")
}

fn looks_like_obj(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(&bytes[..bytes.len().min(65536)]);
    let mut has_v = false;
    let mut has_f = false;
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => has_v = true,
            Some("f") => has_f = true,
            _ => {}
        }
    }
    has_v && has_f
}

fn detect(path: &Path, bytes: &[u8]) -> Option<Format> {
    // Confident content signatures first.
    if first_token(bytes).is_some_and(is_off_header) {
        return Some(Format::Off);
    }
    if binary_stl_size_matches(bytes) {
        return Some(Format::Stl);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => return Some(Format::Obj),
        Some("off") => return Some(Format::Off),
        Some("stl") => return Some(Format::Stl),
        _ => {}
    }
    if starts_with_solid(bytes) {
        return Some(Format::Stl);
    }
    if looks_like_obj(bytes) {
        return Some(Format::Obj);
    }
    None
}

fn parse_err(path: &Path, line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn as_text<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a str, MeshError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        parse_err(path, line, "the file is not valid UTF-8 text")
    })
}

type Raw = (Vec<DVec3>, Vec<Vec<usize>>);

// ---------------------------------------------------------------------------------------
// OFF

fn parse_off(path: &Path, bytes: &[u8]) -> Result<Raw, MeshError> {
    let text = as_text(path, bytes)?;
    // Non-empty lines with comments stripped, with their 1-based line numbers.
    let mut lines = text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("").trim();
        (!l.is_empty()).then_some((i + 1, l))
    });
    let last_line = text.lines().count().max(1);

    let (hline, header) = lines
        .next()
        .ok_or_else(|| parse_err(path, 1, "empty file: expected an 'OFF' header"))?;
    let mut htoks = header.split_whitespace();
    let magic = htoks.next().unwrap_or("");
    if !is_off_header(magic) {
        return Err(parse_err(
            path,
            hline,
            format!("expected an 'OFF' header, found '{magic}'"),
        ));
    }
    let mut rest: Vec<&str> = htoks.collect();
    let mut cline = hline;
    if rest.is_empty() {
        let (l, s) = lines.next().ok_or_else(|| {
            parse_err(
                path,
                last_line,
                "unexpected end of file: expected the counts line 'vertices faces edges'",
            )
        })?;
        cline = l;
        rest = s.split_whitespace().collect();
    }
    if rest.len() < 2 {
        return Err(parse_err(
            path,
            cline,
            "expected the counts 'vertices faces [edges]'",
        ));
    }
    let count = |tok: &str, what: &str| {
        tok.parse::<usize>().map_err(|_| {
            parse_err(
                path,
                cline,
                format!("cannot parse {what} count '{tok}' as a non-negative integer"),
            )
        })
    };
    let nv = count(rest[0], "vertex")?;
    let nf = count(rest[1], "face")?;

    let mut vertices = Vec::new();
    for i in 0..nv {
        let (l, s) = lines.next().ok_or_else(|| {
            parse_err(
                path,
                last_line,
                format!("unexpected end of file: expected {nv} vertices, found {i}"),
            )
        })?;
        let toks: Vec<&str> = s.split_whitespace().collect();
        if toks.len() < 3 {
            return Err(parse_err(
                path,
                l,
                format!(
                    "vertex {i} (0-based) needs 3 coordinates, found {}",
                    toks.len()
                ),
            ));
        }
        let mut c = [0.0f64; 3];
        for (j, tok) in toks[..3].iter().enumerate() {
            c[j] = tok.parse::<f64>().map_err(|_| {
                parse_err(
                    path,
                    l,
                    format!("vertex {i} (0-based): cannot parse '{tok}' as a number"),
                )
            })?;
        }
        vertices.push(DVec3::from_array(c));
    }
    let mut polygons = Vec::new();
    for f in 0..nf {
        let (l, s) = lines.next().ok_or_else(|| {
            parse_err(
                path,
                last_line,
                format!("unexpected end of file: expected {nf} faces, found {f}"),
            )
        })?;
        let toks: Vec<&str> = s.split_whitespace().collect();
        let n = toks
            .first()
            .and_then(|t| t.parse::<usize>().ok())
            .ok_or_else(|| {
                parse_err(
                    path,
                    l,
                    format!(
                        "face {f} (0-based): expected the corner count, found '{}'",
                        toks.first().copied().unwrap_or("")
                    ),
                )
            })?;
        if toks.len() <= n {
            return Err(parse_err(
                path,
                l,
                format!(
                    "face {f} (0-based) declares {n} corners but lists {}",
                    toks.len() - 1
                ),
            ));
        }
        let mut poly = Vec::with_capacity(n.min(64));
        for tok in &toks[1..=n] {
            poly.push(tok.parse::<usize>().map_err(|_| {
                parse_err(
                    path,
                    l,
                    format!(
                        "face {f} (0-based): cannot parse vertex index '{tok}' as a non-negative integer"
                    ),
                )
            })?);
        }
        polygons.push(poly);
    }
    Ok((vertices, polygons))
}

// ---------------------------------------------------------------------------------------
// OBJ (tobj)

fn parse_obj(path: &Path, bytes: &[u8]) -> Result<Raw, MeshError> {
    // `..Default::default()` keeps this compiling if tobj's optional features get enabled.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = std::io::Cursor::new(bytes);
    // Materials are irrelevant: never touch .mtl files.
    let result = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed));
    let models = match result {
        Ok((models, _materials)) => models,
        Err(e) => return Err(obj_error(path, bytes, e)),
    };
    let mut vertices = Vec::new();
    let mut polygons = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = vertices.len();
        for p in m.positions.chunks_exact(3) {
            vertices.push(DVec3::new(p[0], p[1], p[2]));
        }
        let idx: Vec<usize> = m.indices.iter().map(|&i| base + i as usize).collect();
        if m.face_arities.is_empty() {
            for t in idx.chunks(3) {
                polygons.push(t.to_vec());
            }
        } else {
            let mut at = 0usize;
            for &n in &m.face_arities {
                let end = (at + n as usize).min(idx.len());
                polygons.push(idx[at..end].to_vec());
                at = end;
            }
        }
    }
    if models.len() > 1 {
        // tobj re-indexes each object/group separately, duplicating shared vertices;
        // merge bit-identical positions back together.
        Ok(weld_exact(vertices, polygons))
    } else {
        Ok((vertices, polygons))
    }
}

/// Map a tobj error to a MeshError, locating the offending line where possible.
fn obj_error(path: &Path, bytes: &[u8], e: tobj::LoadError) -> MeshError {
    let text = String::from_utf8_lossy(bytes);
    let mut nv: i64 = 0;
    let mut face = 0usize;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut toks = line.split_whitespace();
        match toks.next() {
            Some("v") => {
                let rest: Vec<&str> = toks.collect();
                if rest.len() < 3 || rest.iter().take(3).any(|t| t.parse::<f64>().is_err()) {
                    return parse_err(
                        path,
                        line_no,
                        format!("{e}: bad vertex position '{}'", line.trim()),
                    );
                }
                nv += 1;
            }
            Some("f") => {
                for tok in toks {
                    let vtok = tok.split('/').next().unwrap_or("");
                    let Ok(raw) = vtok.parse::<i64>() else {
                        return parse_err(path, line_no, format!("{e}: bad face corner '{tok}'"));
                    };
                    let resolved = if raw < 0 { nv + raw } else { raw - 1 };
                    if raw == 0 || resolved < 0 {
                        return parse_err(
                            path,
                            line_no,
                            format!("{e}: face corner '{tok}' refers to no vertex"),
                        );
                    }
                    if resolved >= nv && matches!(e, tobj::LoadError::FaceVertexOutOfBounds) {
                        return MeshError::BadIndex {
                            face,
                            index: resolved as usize,
                        };
                    }
                }
                face += 1;
            }
            _ => {}
        }
    }
    parse_err(path, 0, format!("{e} (line unknown)"))
}

// ---------------------------------------------------------------------------------------
// STL

fn parse_stl(path: &Path, bytes: &[u8]) -> Result<Raw, MeshError> {
    if binary_stl_size_matches(bytes) {
        return parse_stl_binary(path, bytes);
    }
    if starts_with_solid(bytes) && std::str::from_utf8(bytes).is_ok() {
        return parse_stl_ascii(path, bytes);
    }
    if bytes.len() < 84 {
        return Err(parse_err(
            path,
            0,
            format!(
                "not an ASCII STL (no 'solid' header) and too short for a binary STL: {} bytes, a binary STL needs at least 84 (header ends at byte offset 84)",
                bytes.len()
            ),
        ));
    }
    parse_stl_binary(path, bytes)
}

fn parse_stl_binary(path: &Path, bytes: &[u8]) -> Result<Raw, MeshError> {
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let need = 84u64 + 50 * n as u64;
    if (bytes.len() as u64) < need {
        return Err(parse_err(
            path,
            0,
            format!(
                "binary STL declares {n} triangles (needs {need} bytes) but the file has {} bytes; it is truncated at byte offset {} (triangle {} (0-based))",
                bytes.len(),
                bytes.len(),
                (bytes.len().saturating_sub(84)) / 50
            ),
        ));
    }
    let mut vertices = Vec::with_capacity(3 * n);
    let mut polygons = Vec::with_capacity(n);
    let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    for t in 0..n {
        let base = 84 + 50 * t + 12;
        for c in 0..3 {
            let o = base + 12 * c;
            vertices.push(DVec3::new(
                f64::from(f(o)),
                f64::from(f(o + 4)),
                f64::from(f(o + 8)),
            ));
        }
        polygons.push(vec![3 * t, 3 * t + 1, 3 * t + 2]);
    }
    Ok((vertices, polygons))
}

fn parse_stl_ascii(path: &Path, bytes: &[u8]) -> Result<Raw, MeshError> {
    let text = as_text(path, bytes)?;
    let mut vertices = Vec::new();
    let mut polygons = Vec::new();
    let mut current: Option<Vec<usize>> = None;
    let mut facet_line = 0usize;
    for (i, line) in text.lines().enumerate() {
        let l = i + 1;
        let toks: Vec<&str> = line.split_whitespace().collect();
        let Some(kw) = toks.first() else { continue };
        match kw.to_ascii_lowercase().as_str() {
            "solid" | "endsolid" | "outer" | "endloop" => {}
            "facet" => {
                if current.is_some() {
                    return Err(parse_err(
                        path,
                        l,
                        "'facet' inside a facet (missing 'endfacet')",
                    ));
                }
                current = Some(Vec::new());
                facet_line = l;
            }
            "vertex" => {
                let Some(poly) = current.as_mut() else {
                    return Err(parse_err(path, l, "'vertex' outside a facet"));
                };
                if toks.len() < 4 {
                    return Err(parse_err(path, l, "'vertex' needs 3 coordinates"));
                }
                let mut c = [0.0f64; 3];
                for (j, tok) in toks[1..4].iter().enumerate() {
                    c[j] = tok.parse::<f64>().map_err(|_| {
                        parse_err(path, l, format!("cannot parse '{tok}' as a number"))
                    })?;
                }
                poly.push(vertices.len());
                vertices.push(DVec3::from_array(c));
            }
            "endfacet" => {
                let Some(poly) = current.take() else {
                    return Err(parse_err(path, l, "'endfacet' without 'facet'"));
                };
                if poly.len() < 3 {
                    return Err(parse_err(
                        path,
                        facet_line,
                        format!(
                            "facet {} (0-based) has {} vertices, expected 3",
                            polygons.len(),
                            poly.len()
                        ),
                    ));
                }
                polygons.push(poly);
            }
            other => {
                return Err(parse_err(
                    path,
                    l,
                    format!("unexpected keyword '{other}' in ASCII STL"),
                ));
            }
        }
    }
    if current.is_some() {
        return Err(parse_err(
            path,
            facet_line,
            "facet not closed ('endfacet' missing at end of file)",
        ));
    }
    Ok((vertices, polygons))
}

// ---------------------------------------------------------------------------------------
// Welding

fn remap_polygons(polygons: Vec<Vec<usize>>, remap: &[usize]) -> Vec<Vec<usize>> {
    polygons
        .into_iter()
        .map(|p| {
            p.into_iter()
                .map(|i| remap.get(i).copied().unwrap_or(i))
                .collect()
        })
        .collect()
}

fn bits(v: DVec3) -> [u64; 3] {
    // +0.0 turns -0.0 into 0.0 so both weld.
    [
        (v.x + 0.0).to_bits(),
        (v.y + 0.0).to_bits(),
        (v.z + 0.0).to_bits(),
    ]
}

/// Merge bit-identical positions (first occurrence wins; order preserved).
fn weld_exact(vertices: Vec<DVec3>, polygons: Vec<Vec<usize>>) -> Raw {
    let mut map: HashMap<[u64; 3], usize> = HashMap::new();
    let mut out = Vec::new();
    let mut remap = Vec::with_capacity(vertices.len());
    for v in vertices {
        let id = *map.entry(bits(v)).or_insert_with(|| {
            out.push(v);
            out.len() - 1
        });
        remap.push(id);
    }
    let polygons = remap_polygons(polygons, &remap);
    (out, polygons)
}

/// Merge vertices closer than 1e-9 of the bbox diagonal (exactly coincident ones always).
fn weld(vertices: Vec<DVec3>, polygons: Vec<Vec<usize>>) -> Raw {
    if vertices.iter().any(|v| !v.is_finite()) {
        return weld_exact(vertices, polygons);
    }
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in &vertices {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    let tol = 1e-9 * (hi - lo).length();
    if !(tol > 0.0 && tol.is_finite()) {
        return weld_exact(vertices, polygons);
    }
    let cell = |v: DVec3| {
        let q = (v - lo) / tol;
        (q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    let mut out: Vec<DVec3> = Vec::new();
    let mut remap = Vec::with_capacity(vertices.len());
    for v in vertices {
        let (cx, cy, cz) = cell(v);
        let mut found: Option<usize> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                        for &id in list {
                            if out[id].distance(v) <= tol && found.is_none_or(|f| id < f) {
                                found = Some(id);
                            }
                        }
                    }
                }
            }
        }
        let id = match found {
            Some(id) => id,
            None => {
                out.push(v);
                grid.entry((cx, cy, cz)).or_default().push(out.len() - 1);
                out.len() - 1
            }
        };
        remap.push(id);
    }
    let polygons = remap_polygons(polygons, &remap);
    (out, polygons)
}

#[cfg(test)]
mod tests;
