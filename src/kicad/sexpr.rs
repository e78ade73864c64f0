//! A small s-expression printer for KiCad files. Numbers go through [`num`] so the output
//! never holds exponents, `-0` or binary-float noise like `0.30000000000000004`.

/// A millimetre value on KiCad's 1 nm grid, printed with at most six decimals.
pub(crate) fn num(x: f64) -> String {
    let mut s = String::with_capacity(12);
    push_num(&mut s, x);
    s
}

/// [`num`] appended to `s` without an allocation of its own: a filled board holds up to a
/// million polygon vertices, and formatting each through `format!` was most of the write.
pub(crate) fn push_num(s: &mut String, x: f64) {
    let nm = (x * 1e6).round() as i64;
    if nm < 0 {
        s.push('-');
    }
    let a = nm.unsigned_abs();
    let (int, mut frac) = (a / 1_000_000, a % 1_000_000);
    push_digits(s, int, 0);
    if frac != 0 {
        let mut width = 6;
        while frac % 10 == 0 {
            frac /= 10;
            width -= 1;
        }
        s.push('.');
        push_digits(s, frac, width);
    }
}

/// `v` in decimal, left-padded with zeros to `width` digits.
fn push_digits(s: &mut String, mut v: u64, width: usize) {
    let mut buf = [b'0'; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    i = i.min(buf.len() - width);
    s.push_str(std::str::from_utf8(&buf[i..]).unwrap_or("0"));
}

/// A KiCad string literal.
pub(crate) fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A deterministic UUID (version-5 layout) from a textual key, so the same board always gets
/// the same ids and DRC reports stay diffable.
pub(crate) fn uuid(key: &str) -> String {
    // two independent FNV-1a 64-bit hashes give 128 bits
    let h = |seed: u64| {
        let mut x = seed;
        for b in key.bytes() {
            x ^= b as u64;
            x = x.wrapping_mul(0x0000_0100_0000_01b3);
        }
        // final avalanche
        crate::geom::splitmix64_mix(x)
    };
    let a = h(0xcbf2_9ce4_8422_2325);
    let b = h(0x8422_2325_cbf2_9ce4);
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&a.to_be_bytes());
    bytes[8..].copy_from_slice(&b.to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x50;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_exact() {
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-1e-9), "0");
        assert_eq!(num(1e-6), "0.000001");
        assert_eq!(num(-12.5), "-12.5");
        assert_eq!(num(100.0), "100");
        assert_eq!(num(1e7), "10000000");
        assert_eq!(num(-0.05), "-0.05");
        assert_eq!(num(3.000120), "3.00012");
    }

    /// The allocation-free printer says what `format!` with six decimals, trimmed, says.
    #[test]
    fn push_num_agrees_with_format() {
        let mut x = -1234.5678f64;
        while x < 1234.0 {
            let nm = (x * 1e6).round() as i64;
            let want = {
                let a = nm.unsigned_abs();
                let f = format!("{:06}", a % 1_000_000);
                let f = f.trim_end_matches('0');
                let sign = if nm < 0 { "-" } else { "" };
                let int = a / 1_000_000;
                if f.is_empty() {
                    format!("{sign}{int}")
                } else {
                    format!("{sign}{int}.{f}")
                }
            };
            assert_eq!(num(x), want, "{x}");
            x += 0.987_654_3;
        }
    }

    #[test]
    fn uuids_are_stable_and_distinct() {
        assert_eq!(uuid("a"), uuid("a"));
        assert_ne!(uuid("edge 1"), uuid("edge 2"));
        assert_eq!(uuid("x").len(), 36);
    }

    #[test]
    fn numbers_read_back_with_lexpr() {
        for x in [0.3, -7.25, 123.456789, 0.000001] {
            let v = lexpr::from_str(&format!("(at {})", num(x))).unwrap();
            let got = v
                .as_cons()
                .unwrap()
                .cdr()
                .as_cons()
                .unwrap()
                .car()
                .as_f64()
                .unwrap();
            assert!((got - x).abs() < 1e-12);
        }
    }
}
