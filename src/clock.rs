//! The wall clock behind the report's seconds. `std::time::Instant::now` panics on
//! `wasm32-unknown-unknown` (that target has no clock), so there the time comes from the page:
//! the module imports `env.pcbend_now_ms` (the page's glue gives `performance.now()`).
//! Timings only ever go into the report; no result depends on them.

#[cfg(not(target_arch = "wasm32"))]
pub(crate) use std::time::Instant;

#[cfg(target_arch = "wasm32")]
pub(crate) use page::Instant;

#[cfg(target_arch = "wasm32")]
mod page {
    use std::time::Duration;

    #[link(wasm_import_module = "env")]
    unsafe extern "C" {
        /// Milliseconds since an arbitrary start, never decreasing (`performance.now()`).
        fn pcbend_now_ms() -> f64;
    }

    /// A moment, in the page's milliseconds.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Instant(f64);

    impl Instant {
        pub(crate) fn now() -> Instant {
            // SAFETY: an imported function without arguments returning a number.
            Instant(unsafe { pcbend_now_ms() })
        }

        pub(crate) fn elapsed(&self) -> Duration {
            Duration::from_secs_f64((Instant::now().0 - self.0).max(0.0) / 1000.0)
        }
    }
}
