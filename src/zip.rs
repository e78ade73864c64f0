//! ZIP archives (PKWARE APPNOTE 6.3.x, the subset every unzip reads: no ZIP64, no encryption,
//! a fixed 1980-01-01 time so the same files give the same archive). Entries are stored, or
//! deflated (method 8, by `miniz_oxide`, pure Rust) when asked and smaller. The fab package's
//! Gerber zip stores (every fab house reads it; Gerbers are small); the web page's download
//! deflates (a board with fills is tens of MB of text).

/// CRC-32 (IEEE 802.3, reflected, as ZIP uses).
fn crc32(data: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (n, t) in table.iter_mut().enumerate() {
        let mut c = n as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c = table[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8);
    }
    !c
}

/// An archive of `entries` (name with `/` between folders, bytes), in their order.
pub(crate) fn archive(entries: &[(String, Vec<u8>)], deflate: bool) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in entries {
        let off = out.len() as u32;
        let crc = crc32(data);
        let packed = deflate
            .then(|| miniz_oxide::deflate::compress_to_vec(data, 6))
            .filter(|z| z.len() < data.len());
        let (method, body): (u16, &[u8]) = match &packed {
            Some(z) => (8, z),
            None => (0, data),
        };
        let n = name.as_bytes();
        let hdr = |sig: u32, central: bool| {
            let mut h = Vec::new();
            h.extend(sig.to_le_bytes());
            if central {
                h.extend(20u16.to_le_bytes()); // made by
            }
            h.extend(20u16.to_le_bytes()); // version needed
            h.extend(0u16.to_le_bytes()); // flags
            h.extend(method.to_le_bytes());
            h.extend(0u16.to_le_bytes()); // time
            h.extend(0x21u16.to_le_bytes()); // date 1980-01-01
            h.extend(crc.to_le_bytes());
            h.extend((body.len() as u32).to_le_bytes());
            h.extend((data.len() as u32).to_le_bytes());
            h.extend((n.len() as u16).to_le_bytes());
            h.extend(0u16.to_le_bytes()); // extra
            if central {
                h.extend(0u16.to_le_bytes()); // comment
                h.extend(0u16.to_le_bytes()); // disk
                h.extend(0u16.to_le_bytes()); // internal attrs
                h.extend(0u32.to_le_bytes()); // external attrs
                h.extend(off.to_le_bytes());
            }
            h.extend(n);
            h
        };
        out.extend(hdr(0x0403_4b50, false));
        out.extend(body);
        central.extend(hdr(0x0201_4b50, true));
    }
    let cd_off = out.len() as u32;
    let cd_len = central.len() as u32;
    out.extend(central);
    out.extend(0x0605_4b50u32.to_le_bytes());
    out.extend([0u8; 4]);
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend(cd_len.to_le_bytes());
    out.extend(cd_off.to_le_bytes());
    out.extend(0u16.to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_known_value() {
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
    }

    /// Reads the local entries back: (name, method, bytes as stored).
    fn entries(z: &[u8]) -> Vec<(String, u16, Vec<u8>, u32)> {
        let mut out = Vec::new();
        let mut at = 0;
        let u16_at = |i: usize| u16::from_le_bytes([z[i], z[i + 1]]);
        let u32_at = |i: usize| u32::from_le_bytes([z[i], z[i + 1], z[i + 2], z[i + 3]]);
        while u32_at(at) == 0x0403_4b50 {
            let method = u16_at(at + 8);
            let crc = u32_at(at + 14);
            let size = u32_at(at + 18) as usize;
            let n = u16_at(at + 26) as usize;
            let name = String::from_utf8(z[at + 30..at + 30 + n].to_vec()).unwrap();
            let body = z[at + 30 + n..at + 30 + n + size].to_vec();
            out.push((name, method, body, crc));
            at += 30 + n + size;
        }
        out
    }

    #[test]
    fn archives_list_their_entries_and_deflate_reads_back() {
        let big = "(segment (start 1.0 2.0) (end 3.0 4.0))\n"
            .repeat(500)
            .into_bytes();
        let files = vec![
            ("a.txt".to_string(), b"hello".to_vec()),
            ("dir/b.kicad_pcb".to_string(), big.clone()),
        ];
        for deflate in [false, true] {
            let z = archive(&files, deflate);
            let end = &z[z.len() - 22..];
            assert_eq!(&end[0..4], &[0x50, 0x4b, 0x05, 0x06]);
            assert_eq!(u16::from_le_bytes([end[10], end[11]]), 2);
            let e = entries(&z);
            assert_eq!(e[0].0, "a.txt");
            assert_eq!(e[0].1, 0, "5 bytes do not shrink: stored");
            assert_eq!(e[1].1, if deflate { 8 } else { 0 });
            let back = if deflate {
                miniz_oxide::inflate::decompress_to_vec(&e[1].2).unwrap()
            } else {
                e[1].2.clone()
            };
            assert_eq!(back, big);
            assert_eq!(e[1].3, crc32(&big));
        }
        assert!(archive(&files, true).len() < big.len() / 10);
    }
}
