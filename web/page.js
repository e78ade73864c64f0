// pcbend in the browser: pick or drop a mesh, choose the options, run pcbend (pcbend.wasm in
// worker.js), see the unfolded board (the sheet drawing) and the folded object with its LEDs
// (view.js, the live preview's renderer), download the zip of every file the command line
// writes. Nothing is fetched but this page's own files and the mesh.
//
// Test hook: `index.html?mesh=URL` (same origin) fetches that mesh and runs with the options
// in the query (`module=big`, `heuristic=perimeter`, `max_board=150x150`, `support=0|1`,
// `support_shell=2`, `diffuser=0|1`; support and diffuser are on unless 0). document.body.dataset then holds status (idle, running,
// done, error), leds, board-sha256 (SHA-256 of the .kicad_pcb, hex), seconds (the run in the
// worker), error (the command line's error line), stages (the stages the progress bar showed,
// comma-separated), faces (faces placed and routed, as the bar counted them).
'use strict';
(function () {
  const $ = (id) => document.getElementById(id);
  const data = document.body.dataset;
  const view = PcbendView.create($('view'), null);
  let mesh = null; // {name, bytes}
  let worker = null;
  let zip = null; // {name, blob}

  // ---------------------------------------------------------------- options

  function options() {
    const o = { mesh: mesh.name, module: $('module').value, heuristic: $('heuristic').value };
    const mb = $('max_board').value.trim();
    if (mb) o.max_board = mb;
    if ($('support').checked) o.support = true;
    const sh = $('support_shell').value.trim();
    if (sh) o.support_shell = Number(sh);
    if ($('diffuser').checked) o.diffuser = true;
    return o;
  }

  function fromQuery(q) {
    if (q.has('module')) $('module').value = q.get('module');
    if (q.has('heuristic')) $('heuristic').value = q.get('heuristic');
    if (q.has('max_board')) $('max_board').value = q.get('max_board');
    if (q.has('support')) $('support').checked = q.get('support') === '1';
    if (q.has('support_shell')) $('support_shell').value = q.get('support_shell');
    if (q.has('diffuser')) $('diffuser').checked = q.get('diffuser') === '1';
  }

  // ---------------------------------------------------------------- state

  function setError(text) {
    $('banner').textContent = text;
    $('banner').style.display = text ? 'block' : 'none';
    if (text) data.error = text; else delete data.error;
  }

  function busy(on) {
    $('run').disabled = on || !mesh;
    $('cancel').disabled = !on;
    $('download').disabled = on || !zip;
  }

  function setMesh(name, bytes) {
    mesh = { name, bytes };
    $('meshname').textContent = `${name} (${(bytes.byteLength / 1024).toFixed(0)} kB)`;
    busy(false);
  }

  // ---------------------------------------------------------------- running

  function run() {
    if (!mesh) return;
    if (worker) worker.terminate();
    setError('');
    zip = null;
    data.status = 'running';
    delete data.leds;
    delete data.boardSha256;
    data.stages = '';
    data.faces = 0;
    $('summary').textContent = '';
    $('progress').removeAttribute('value');
    $('stage').textContent = 'starting…';
    busy(true);
    worker = new Worker('worker.js');
    worker.onmessage = (e) => {
      const m = e.data;
      if (m.type === 'progress') {
        if (!data.stages.split(',').includes(m.stage)) data.stages = data.stages ? `${data.stages},${m.stage}` : m.stage;
        if (m.total) data.faces = m.done;
        $('stage').textContent = m.total ? `${m.stage}: ${m.done} / ${m.total} faces` : `${m.stage}…`;
        if (m.total) $('progress').value = m.done / m.total; else $('progress').removeAttribute('value');
      } else if (m.type === 'done') {
        finish(m.header, new Uint8Array(m.blob)).catch((err) => fail(`pcbend: error: the page could not show the result: ${err.message}`));
      } else {
        fail(m.error);
      }
    };
    worker.onerror = (e) => fail(`pcbend: error: the page's worker failed: ${e.message}`);
    // the worker gets a copy: the mesh stays here for the next run
    worker.postMessage({ mesh: mesh.bytes.slice(0), options: options() });
  }

  function fail(text) {
    if (worker) { worker.terminate(); worker = null; }
    $('progress').value = 0;
    $('stage').textContent = 'failed';
    setError(text);
    data.status = 'error';
    busy(false);
  }

  function cancel() {
    if (!worker) return;
    worker.terminate();
    worker = null;
    $('progress').value = 0;
    $('stage').textContent = 'cancelled';
    data.status = 'idle';
    busy(false);
  }

  const bytesOf = (blob, span) => blob.subarray(span.offset, span.offset + span.len);

  async function sha256(bytes) {
    if (!(crypto && crypto.subtle)) return 'unavailable: the page is not in a secure context (serve it on localhost or https)';
    const h = new Uint8Array(await crypto.subtle.digest('SHA-256', bytes));
    return Array.from(h, (b) => b.toString(16).padStart(2, '0')).join('');
  }

  async function finish(h, blob) {
    worker.terminate();
    worker = null;
    const file = (name) => h.files.find((f) => f.name === name);
    const utf8 = new TextDecoder();
    const board = file(`${h.name}.kicad_pcb`);
    const report = JSON.parse(utf8.decode(bytesOf(blob, file(`${h.name}.json`))));
    showSheet(utf8.decode(bytesOf(blob, h.sheet_svg)));
    const map = file(`${h.name}.leds.json`);
    if (map) {
      const scene = PcbendView.sceneOfLedMap(JSON.parse(utf8.decode(bytesOf(blob, map))), h.name);
      view.setScene(scene);
      view.setRgb(whiteAtLimit(scene.leds, report.power));
    }
    zip = { name: h.zip.name, blob: new Blob([bytesOf(blob, h.zip)], { type: 'application/zip' }) };
    $('progress').value = 1;
    $('stage').textContent = `done in ${h.seconds.toFixed(1)} s`;
    // the command line's summary (its warnings included), files and time last
    $('summary').textContent = h.summary;
    data.leds = h.leds;
    data.seconds = h.seconds.toFixed(2);
    data.boardSha256 = await sha256(bytesOf(blob, board));
    data.status = 'done';
    busy(false);
  }

  // Every LED white at the share of full white the board's power limit allows (no shaders in
  // the page: light is the command line's `pcbend light`).
  function whiteAtLimit(n, power) {
    const share = power && power.full_white_a > 0 ? Math.min(1, power.limit_a / power.full_white_a) : 1;
    return new Uint8Array(3 * n).fill(Math.round(255 * share));
  }

  // ---------------------------------------------------------------- the sheet view

  let box = null, home = null;
  function showSheet(svgText) {
    const el = $('sheet');
    el.innerHTML = svgText;
    const svg = el.querySelector('svg');
    svg.removeAttribute('width');
    svg.removeAttribute('height');
    home = svg.getAttribute('viewBox').split(/[ ,]+/).map(Number);
    box = home.slice();
  }
  function setBox() {
    const svg = $('sheet').querySelector('svg');
    if (svg) svg.setAttribute('viewBox', box.join(' '));
  }
  let pan = null;
  $('sheet').addEventListener('pointerdown', (e) => { pan = { x: e.clientX, y: e.clientY }; $('sheet').setPointerCapture(e.pointerId); });
  $('sheet').addEventListener('pointermove', (e) => {
    if (!pan || !box) return;
    const r = $('sheet').getBoundingClientRect();
    const k = Math.max(box[2] / r.width, box[3] / r.height);
    box[0] -= (e.clientX - pan.x) * k;
    box[1] -= (e.clientY - pan.y) * k;
    pan = { x: e.clientX, y: e.clientY };
    setBox();
  });
  $('sheet').addEventListener('pointerup', () => { pan = null; });
  $('sheet').addEventListener('wheel', (e) => {
    if (!box) return;
    e.preventDefault();
    const r = $('sheet').getBoundingClientRect();
    const f = Math.exp(e.deltaY * 0.001);
    const fx = (e.clientX - r.left) / r.width, fy = (e.clientY - r.top) / r.height;
    const w = box[2] * f, h = box[3] * f;
    box = [box[0] + (box[2] - w) * fx, box[1] + (box[3] - h) * fy, w, h];
    setBox();
  }, { passive: false });
  $('sheet').addEventListener('dblclick', () => { if (home) { box = home.slice(); setBox(); } });

  // ---------------------------------------------------------------- input

  function readFile(f) {
    f.arrayBuffer().then((b) => setMesh(f.name, b), (err) => setError(`pcbend: error: cannot read ${f.name}: ${err.message}`));
  }
  $('file').addEventListener('change', (e) => { if (e.target.files[0]) readFile(e.target.files[0]); });
  document.addEventListener('dragover', (e) => { e.preventDefault(); $('drop').classList.add('over'); });
  document.addEventListener('dragleave', () => $('drop').classList.remove('over'));
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    $('drop').classList.remove('over');
    if (e.dataTransfer.files[0]) readFile(e.dataTransfer.files[0]);
  });
  $('run').addEventListener('click', run);
  $('cancel').addEventListener('click', cancel);
  $('download').addEventListener('click', () => {
    if (!zip) return;
    const a = document.createElement('a');
    a.href = URL.createObjectURL(zip.blob);
    a.download = zip.name;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  });

  // ---------------------------------------------------------------- the test hook

  const q = new URLSearchParams(location.search);
  fromQuery(q);
  if (q.has('mesh')) {
    const url = new URL(q.get('mesh'), location.href);
    if (url.origin !== location.origin) {
      fail(`pcbend: error: ?mesh= must be on this page's own server, got ${url.origin}`);
    } else {
      fetch(url).then((r) => {
        if (!r.ok) throw new Error(`HTTP ${r.status}`);
        return r.arrayBuffer();
      }).then((b) => {
        setMesh(decodeURIComponent(url.pathname.split('/').pop()), b);
        run();
      }).catch((err) => fail(`pcbend: error: cannot fetch the mesh ${url.pathname}: ${err.message}`));
    }
  }
})();
