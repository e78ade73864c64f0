// pcbend light --serve: the live preview page's script (served by pcbend; nothing else is
// fetched). view.js draws the folded object from /map; this colours its LEDs with the frames
// pcbend streams on /events (server-sent events, one `frame` event per frame: the RGB bytes in
// chain order, base64), the same bytes the LEDs get over DDP or serial.
//
// For tests and scripts, document.body.dataset holds: leds (LEDs in the last picture), frames
// (frames received), drawn (pictures drawn), hash (FNV-1a of the last frame's bytes, 8 hex
// digits), reloads (shader reloads seen), error (the banner's text, empty when none), fps
// (frames received per second), drawms (mean time of a picture, ms).
'use strict';
(function () {
  const canvas = document.getElementById('view');
  const banner = document.getElementById('banner');
  const status = document.getElementById('status');
  const data = document.body.dataset;

  let scene = null; // /map
  let frames = 0, reloads = 0;
  let arrivals = []; // times of recent frames, for frames/s
  let loading = false;
  const view = PcbendView.create(canvas, (s) => {
    data.leds = s.leds;
    data.drawn = s.drawn;
    data.drawms = s.drawms;
  });

  // ---------------------------------------------------------------- data

  function fnv1a(bytes) {
    let h = 0x811c9dc5;
    for (let i = 0; i < bytes.length; i++) {
      h ^= bytes[i];
      h = Math.imul(h, 0x01000193) >>> 0;
    }
    return h.toString(16).padStart(8, '0');
  }

  function decode(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }

  function showStatus() {
    const now = performance.now();
    arrivals = arrivals.filter((t) => now - t < 2000);
    const fps = arrivals.length > 1 ? (arrivals.length - 1) / ((arrivals[arrivals.length - 1] - arrivals[0]) / 1000) : 0;
    data.fps = fps.toFixed(1);
    if (scene) status.textContent = `${scene.name}: ${scene.leds} LEDs · ${fps.toFixed(1)} frames/s · ${frames} frames`;
  }

  function setError(text) {
    data.error = text;
    banner.textContent = text;
    banner.style.display = text ? 'block' : 'none';
  }

  // ---------------------------------------------------------------- stream

  function loadMap() {
    if (loading) return;
    loading = true;
    fetch('/map', { cache: 'no-store' })
      .then((r) => { if (!r.ok) throw new Error(`/map: HTTP ${r.status}`); return r.json(); })
      .then((m) => { scene = m; view.setScene(m); document.title = `${m.name} — pcbend light`; showStatus(); })
      .catch((e) => setError(`cannot load the LED map: ${e.message}`))
      .finally(() => { loading = false; });
  }

  const events = new EventSource('/events');
  events.addEventListener('frame', (e) => {
    const rgb = decode(e.data);
    view.setRgb(rgb);
    frames++;
    arrivals.push(performance.now());
    data.frames = frames;
    data.hash = fnv1a(rgb);
    // pcbend restarted on another map: fetch it again
    if (scene && rgb.length !== 3 * scene.leds) loadMap();
  });
  events.addEventListener('error', (e) => { if (typeof e.data === 'string') setError(e.data); });
  events.addEventListener('ok', () => setError(''));
  events.addEventListener('reload', () => {
    reloads++;
    data.reloads = reloads;
    setError('');
  });
  events.onopen = () => { status.textContent = 'connected'; loadMap(); };
  // (the named 'error' event above carries data; this one is the connection's)
  events.onerror = () => { if (events.readyState !== EventSource.OPEN) status.textContent = 'disconnected — retrying…'; };

  setInterval(showStatus, 500);
  loadMap();
})();
