//! Trigonometry that gives the same bits on every target. `f64::sin` and its kin call the
//! platform's C math library — glibc's on Linux, a port of musl's inside the WebAssembly
//! module — and the two differ in the last bit now and then; the placer's search amplifies one
//! bit into another layout, so the web page's board would not be the command line's. Every
//! transcendental function pcbend uses goes through the `libm` crate (Rust, the same code on
//! every target), and so does glam's (its `libm` feature). `clippy.toml` refuses the std
//! methods, so no new call slips past. (`sqrt`, `+ − × ÷` and `mul_add` are correctly rounded
//! by IEEE 754 and need nothing.)

/// `x.sin_det()` where `x.sin()` would be: see the module docs.
pub(crate) trait Det: Sized {
    fn sin_det(self) -> Self;
    fn cos_det(self) -> Self;
    fn sin_cos_det(self) -> (Self, Self);
    fn tan_det(self) -> Self;
    fn acos_det(self) -> Self;
    fn atan_det(self) -> Self;
    fn atan2_det(self, x: Self) -> Self;
    fn powf_det(self, e: Self) -> Self;
}

impl Det for f64 {
    fn sin_det(self) -> f64 {
        libm::sin(self)
    }
    fn cos_det(self) -> f64 {
        libm::cos(self)
    }
    fn sin_cos_det(self) -> (f64, f64) {
        libm::sincos(self)
    }
    fn tan_det(self) -> f64 {
        libm::tan(self)
    }
    fn acos_det(self) -> f64 {
        libm::acos(self)
    }
    fn atan_det(self) -> f64 {
        libm::atan(self)
    }
    fn atan2_det(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
    fn powf_det(self, e: f64) -> f64 {
        libm::pow(self, e)
    }
}

#[cfg(test)]
mod tests {
    use super::Det;

    #[test]
    fn agrees_with_std_to_an_ulp_or_two() {
        for i in 0..2000 {
            let x = (i as f64 - 1000.0) * 0.01731;
            let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(1.0);
            #[allow(clippy::disallowed_methods)]
            {
                assert!(close(x.sin_det(), x.sin()), "{x}");
                assert!(close(x.cos_det(), x.cos()), "{x}");
                assert!(close(x.atan2_det(0.7), x.atan2(0.7)), "{x}");
                assert!(close(x.atan_det(), x.atan()), "{x}");
                let (s, c) = x.sin_cos_det();
                assert!(close(s, x.sin()) && close(c, x.cos()), "{x}");
                let y = x.abs() + 0.5;
                assert!(close(y.powf_det(1.7), y.powf(1.7)), "{x}");
                let u = (x / 20.0).clamp(-1.0, 1.0);
                assert!(close(u.acos_det(), u.acos()), "{x}");
                let t = x / 1000.0;
                assert!(close(t.tan_det(), t.tan()), "{x}");
            }
        }
    }
}
