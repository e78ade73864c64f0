//! The WebAssembly module's interface (wasm32 only). The page's worker (`web/worker.js`):
//! 1. `pcbend_alloc(n)` twice, copies the options' JSON and the mesh's bytes in;
//! 2. `pcbend_run(opts, opts_len, mesh, mesh_len)` — frees both, keeps the answer;
//! 3. reads `pcbend_result_len()` bytes at `pcbend_result_ptr()`, then `pcbend_result_free()`.
//!
//! Imports (module `env`): `pcbend_now_ms() -> f64`, `pcbend_progress(ptr, len, done, total)`
//! with the stage's name in UTF-8, `pcbend_panic(ptr, len)` with an internal error's message
//! (then the module traps: the worker reports it and starts a fresh module for the next run).

use std::sync::Mutex;

#[link(wasm_import_module = "env")]
unsafe extern "C" {
    fn pcbend_progress(stage: *const u8, len: usize, done: usize, total: usize);
    fn pcbend_panic(message: *const u8, len: usize);
}

static RESULT: Mutex<Vec<u8>> = Mutex::new(Vec::new());

/// A buffer of `len` bytes for the page to fill.
#[unsafe(no_mangle)]
pub extern "C" fn pcbend_alloc(len: usize) -> *mut u8 {
    let mut v = std::mem::ManuallyDrop::new(Vec::<u8>::with_capacity(len.max(1)));
    v.as_mut_ptr()
}

/// Gives back a buffer from [`pcbend_alloc`].
///
/// # Safety
/// `ptr` and `len` are one earlier `pcbend_alloc(len)`'s, not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pcbend_free(ptr: *mut u8, len: usize) {
    // SAFETY: the caller's promise: a Vec's buffer of capacity len.max(1), never freed.
    drop(unsafe { Vec::from_raw_parts(ptr, 0, len.max(1)) });
}

fn progress(stage: &str, done: usize, total: usize) {
    // SAFETY: the page reads `len` bytes at `stage` during the call.
    unsafe { pcbend_progress(stage.as_ptr(), stage.len(), done, total) }
}

/// Runs pcbend; the answer waits at [`pcbend_result_ptr`]. Frees both inputs.
///
/// # Safety
/// Both pairs come from [`pcbend_alloc`] (the page filled `*_len` bytes of each).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pcbend_run(
    opts: *mut u8,
    opts_len: usize,
    mesh: *mut u8,
    mesh_len: usize,
) {
    std::panic::set_hook(Box::new(|info| {
        let m = pcbend::Error::Internal(info.to_string()).line();
        // SAFETY: the page reads `len` bytes at the pointer during the call.
        unsafe { pcbend_panic(m.as_ptr(), m.len()) }
    }));
    // SAFETY: the caller's promise; the page filled opts_len and mesh_len bytes.
    let (o, m) = unsafe {
        (
            Vec::from_raw_parts(opts, opts_len, opts_len.max(1)),
            Vec::from_raw_parts(mesh, mesh_len, mesh_len.max(1)),
        )
    };
    let (header, blob) = crate::run_with_progress(&o, &m, progress);
    drop((o, m));
    let out = crate::answer(&header, &blob);
    *RESULT.lock().unwrap_or_else(|e| e.into_inner()) = out;
}

/// Where the last answer starts.
#[unsafe(no_mangle)]
pub extern "C" fn pcbend_result_ptr() -> *const u8 {
    RESULT.lock().unwrap_or_else(|e| e.into_inner()).as_ptr()
}

/// The last answer's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn pcbend_result_len() -> usize {
    RESULT.lock().unwrap_or_else(|e| e.into_inner()).len()
}

/// Frees the last answer (it can be tens of MB).
#[unsafe(no_mangle)]
pub extern "C" fn pcbend_result_free() {
    *RESULT.lock().unwrap_or_else(|e| e.into_inner()) = Vec::new();
}
