// The page's worker: runs pcbend.wasm off the page's thread, so the page stays responsive and
// Cancel is `worker.terminate()`. One fresh instance per run (a wasm memory never shrinks, and
// a run that panicked leaves its instance unusable); the compiled module is kept.
//
// In:  {mesh: ArrayBuffer, options: {...}} (web/src/lib.rs `Options`).
// Out: {type: 'progress', stage, done, total}, then {type: 'done', header, blob} (header:
//      web/src/lib.rs `Header`; blob: the bytes its spans point into) or {type: 'error', error}.
'use strict';

let compiled = null;
const utf8 = new TextDecoder();
const encode = (s) => new TextEncoder().encode(s);

async function wasmModule() {
  if (!compiled) {
    const r = await fetch('pcbend.wasm');
    if (!r.ok) throw new Error(`pcbend.wasm: HTTP ${r.status}`);
    compiled = await WebAssembly.compile(await r.arrayBuffer());
  }
  return compiled;
}

self.onmessage = async (e) => {
  const { mesh, options } = e.data;
  let memory = null;
  let panic = null;
  const text = (ptr, len) => utf8.decode(new Uint8Array(memory.buffer, ptr, len));
  try {
    const inst = await WebAssembly.instantiate(await wasmModule(), {
      env: {
        pcbend_now_ms: () => performance.now(),
        pcbend_progress: (ptr, len, done, total) =>
          self.postMessage({ type: 'progress', stage: text(ptr, len), done, total }),
        pcbend_panic: (ptr, len) => { panic = text(ptr, len); },
      },
    });
    const x = inst.exports;
    memory = x.memory;
    const put = (bytes) => {
      const p = x.pcbend_alloc(bytes.length);
      new Uint8Array(memory.buffer, p, bytes.length).set(bytes);
      return p;
    };
    const o = encode(JSON.stringify(options));
    const m = new Uint8Array(mesh);
    const op = put(o), mp = put(m);
    const t0 = performance.now();
    try {
      x.pcbend_run(op, o.length, mp, m.length);
    } catch (err) {
      self.postMessage({ type: 'error', error: panic || `pcbend: error: internal error: ${err}` });
      return;
    }
    const seconds = (performance.now() - t0) / 1000;
    const all = new Uint8Array(memory.buffer, x.pcbend_result_ptr(), x.pcbend_result_len()).slice();
    x.pcbend_result_free();
    const hlen = new DataView(all.buffer).getUint32(0, true);
    const header = JSON.parse(utf8.decode(all.subarray(4, 4 + hlen)));
    header.seconds = seconds;
    if (header.status !== 'done') {
      self.postMessage({ type: 'error', error: header.error, header });
      return;
    }
    const blob = all.slice(4 + hlen).buffer;
    self.postMessage({ type: 'done', header, blob }, [blob]);
  } catch (err) {
    self.postMessage({ type: 'error', error: `pcbend: error: the page could not run pcbend: ${err.message || err}` });
  }
};
