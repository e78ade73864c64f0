//! The binary STL writer of the support solid.

use super::TriMesh;

/// Binary STL bytes (80-byte header naming the board, little-endian f32 facets).
pub(crate) fn stl_bytes(m: &TriMesh, name: &str) -> Result<Vec<u8>, String> {
    stl_bytes_titled(m, &format!("pcbend support {name}"))
}

/// Binary STL bytes with `title` (cut to 80 bytes) as the header.
pub fn stl_bytes_titled(m: &TriMesh, title: &str) -> Result<Vec<u8>, String> {
    let count =
        u32::try_from(m.triangles.len()).map_err(|_| "too many triangles for STL".to_string())?;
    if m.triangles
        .iter()
        .any(|t| t.iter().any(|&i| i >= m.vertices.len()))
    {
        return Err("triangle index out of range".into());
    }
    let mut w = Vec::with_capacity(84 + 50 * m.triangles.len());
    let mut header = [0u8; 80];
    let bytes = title.as_bytes();
    let n = bytes.len().min(80);
    header[..n].copy_from_slice(&bytes[..n]);
    w.extend_from_slice(&header);
    w.extend_from_slice(&count.to_le_bytes());
    for t in &m.triangles {
        let [a, b, c] = [m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]];
        let nrm = (b - a).cross(c - a).normalize_or_zero();
        for p in [nrm, a, b, c] {
            for x in [p.x, p.y, p.z] {
                w.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        w.extend_from_slice(&0u16.to_le_bytes());
    }
    Ok(w)
}

/// The mesh as an STL file holds it: coordinates rounded to f32, vertices that became equal
/// merged. Checking this (not the f64 mesh) proves the written file closed.
pub(crate) fn welded_f32(m: &TriMesh) -> TriMesh {
    let mut index = std::collections::BTreeMap::new();
    let mut out = TriMesh::default();
    let remap: Vec<usize> = m
        .vertices
        .iter()
        .map(|v| {
            let key = [v.x as f32, v.y as f32, v.z as f32].map(f32::to_bits);
            *index.entry(key).or_insert_with(|| {
                out.vertices.push(glam::DVec3::new(
                    v.x as f32 as f64,
                    v.y as f32 as f64,
                    v.z as f32 as f64,
                ));
                out.vertices.len() - 1
            })
        })
        .collect();
    out.triangles = m.triangles.iter().map(|t| t.map(|i| remap[i])).collect();
    out
}
