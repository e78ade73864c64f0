// pcbend's renderer of the folded object (Canvas 2D, nothing fetched): the mesh as dim
// flat-shaded triangles, every LED as a package with its light. Used by the live preview
// (`pcbend light --serve`, app.js) and by the web page (web/page.js).
//
// Depth without a z-buffer: the painter's algorithm per face. Faces are drawn back to front;
// an LED facing the camera is drawn just after its face, one facing away just before it, so the
// nearly opaque board dims it (it shows through faintly, as light through FR4 does). The glow
// is bloom added over the finished picture (see the glow buffer below).
//
// PcbendView.create(canvas, onDraw) → { setScene(scene), setRgb(bytes), home() }: a scene is
// what `/map` serves ({name, leds, positions, normals, led_faces, vertices, faces,
// face_normals}); PcbendView.sceneOfLedMap(map, name) makes one from a NAME.leds.json. The
// colours are the RGB bytes in chain order (null: all off). onDraw({leds, drawn, drawms})
// after every picture.
'use strict';
window.PcbendView = (function () {
  function create(canvas, onDraw) {
  const ctx = canvas.getContext('2d');
  const FOV = 40 * Math.PI / 180;
  const HOME = { yaw: -Math.PI / 4, pitch: Math.asin(1 / Math.sqrt(3)), dist: 3.2 }; // pcbend's iso view
  const cam = Object.assign({}, HOME);
  let scene = null;
  let rgb = null;
  let drawn = 0;
  let dirty = true;

  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };

  // Bounds, LEDs per face and the glow size (from the mean LED spacing on the surface).
  function prepare(m) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const p of m.vertices.concat(m.positions)) {
      for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
    }
    if (!(lo[0] <= hi[0])) { lo.fill(-1); hi.fill(1); }
    const center = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
    const radius = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2, 1e-3);
    const byFace = m.faces.map(() => []);
    const loose = [];
    m.led_faces.forEach((f, i) => (f < byFace.length ? byFace[f] : loose).push(i));
    let area = 0;
    const fn = m.faces.map((f, i) => {
      const [a, b, c] = f.map((v) => m.vertices[v]);
      const n = cross(sub(b, a), sub(c, a));
      area += Math.hypot(n[0], n[1], n[2]) / 2;
      return m.face_normals[i] || norm(n);
    });
    const spacing = m.leds > 0 && area > 0 ? Math.sqrt(area / m.leds) : radius / 4;
    return Object.assign(m, { center, radius, byFace, loose, faceNormals: fn, glow: 0.9 * spacing });
  }

  // ---------------------------------------------------------------- drawing

  function camera(w, h) {
    const cp = Math.cos(cam.pitch);
    const off = [cp * Math.cos(cam.yaw), cp * Math.sin(cam.yaw), Math.sin(cam.pitch)];
    const eye = [0, 1, 2].map((k) => scene.center[k] + off[k] * cam.dist * scene.radius);
    const fwd = [-off[0], -off[1], -off[2]];
    const right = norm(cross(fwd, [0, 0, 1]));
    const up = cross(right, fwd);
    const focal = 0.5 * Math.min(w, h) / Math.tan(FOV / 2);
    return { eye, fwd, right, up, focal, w, h };
  }

  // [screen x, screen y, depth] of a point, or null behind the camera.
  function project(c, p) {
    const d = sub(p, c.eye);
    const z = dot(d, c.fwd);
    if (z < 1e-3 * scene.radius) return null;
    return [c.w / 2 + c.focal * dot(d, c.right) / z, c.h / 2 - c.focal * dot(d, c.up) / z, z];
  }

  // The glow is light added over the whole picture (bloom): every lit LED is splatted into a
  // quarter-resolution buffer, blurred (two box passes each way ≈ a Gaussian), and added onto
  // the canvas in one drawImage. That costs the same for 20 or 2,000 LEDs, where a sprite per
  // LED made a 2,000-LED picture ~90 ms in a software-rendered browser.
  const G = 4; // glow buffer scale
  const glowCanvas = document.createElement('canvas');
  const glowCtx = glowCanvas.getContext('2d');
  let glowBuf = null, glowTmp = null, glowImg = null;
  const gains = new Map(); // blur radius → 1 / peak of a blurred unit impulse

  function boxPass(src, dst, w, h, r, alongX) {
    // running-sum box blur along x or y, three channels interleaved
    const n = alongX ? w : h, lines = alongX ? h : w;
    const step = alongX ? 3 : 3 * w, next = alongX ? 3 * w : 3;
    const inv = 1 / (2 * r + 1);
    for (let l = 0; l < lines; l++) {
      for (let k = 0; k < 3; k++) {
        const base = l * next + k;
        let sum = 0;
        for (let i = 0; i <= r && i < n; i++) sum += src[base + i * step];
        for (let i = 0; i < n; i++) {
          dst[base + i * step] = sum * inv;
          const add = i + r + 1, rem = i - r;
          if (add < n) sum += src[base + add * step];
          if (rem >= 0) sum -= src[base + rem * step];
        }
      }
    }
  }

  function blur(buf, tmp, w, h, r) {
    for (let pass = 0; pass < 2; pass++) {
      boxPass(buf, tmp, w, h, r, true);
      boxPass(tmp, buf, w, h, r, false);
    }
  }

  function gain(r) {
    if (!gains.has(r)) {
      const n = 4 * r + 3, b = new Float32Array(3 * n * n), t = new Float32Array(3 * n * n);
      const mid = (n * n - 1) / 2;
      b[3 * mid] = 1;
      blur(b, t, n, n, r);
      gains.set(r, 1 / b[3 * mid]);
    }
    return gains.get(r);
  }

  let drawMs = 0; // mean time of a picture, ms (exponential average)
  function draw() {
    const t0 = performance.now();
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    const gw = Math.ceil(w / G), gh = Math.ceil(h / G);
    if (!glowBuf || glowBuf.length !== 3 * gw * gh) {
      glowCanvas.width = gw;
      glowCanvas.height = gh;
      glowBuf = new Float32Array(3 * gw * gh);
      glowTmp = new Float32Array(3 * gw * gh);
      glowImg = glowCtx.createImageData(gw, gh);
    }
    glowBuf.fill(0);
    ctx.globalCompositeOperation = 'source-over';
    ctx.globalAlpha = 1;
    ctx.fillStyle = '#0b0d10';
    ctx.fillRect(0, 0, w, h);
    const c = camera(w, h);
    const verts = scene.vertices.map((p) => project(c, p));
    const order = [];
    scene.faces.forEach((f, i) => {
      const pv = f.map((v) => verts[v]);
      const z = pv.every(Boolean) ? (pv[0][2] + pv[1][2] + pv[2][2]) / 3 : -1;
      order.push([z, i]);
    });
    order.sort((a, b) => b[0] - a[0]);
    let count = 0;
    // The LEDs of `list` on the side `front` (facing the camera or not): each package in the
    // painter's order (lit: its colour; off: dark grey), its light into the glow buffer.
    const drawLeds = (list, front) => {
      const weight = front ? 1 : 0.25; // seen through the board
      for (const i of list) {
        const p = scene.positions[i];
        if ((dot(scene.normals[i], sub(c.eye, p)) > 0) !== front) continue;
        const s = project(c, p);
        if (!s) continue;
        count++;
        const r = Math.max(1, 0.1 * c.focal * scene.glow / s[2]);
        const R = rgb ? rgb[3 * i] : 0, Gr = rgb ? rgb[3 * i + 1] : 0, B = rgb ? rgb[3 * i + 2] : 0;
        // the package (dark grey, what an unlit LED looks like) plus its light
        ctx.fillStyle = `rgb(${Math.min(255, 42 + R)},${Math.min(255, 45 + Gr)},${Math.min(255, 51 + B)})`;
        ctx.fillRect(s[0] - r, s[1] - r, 2 * r, 2 * r);
        if (R + Gr + B === 0) continue;
        const gx = s[0] / G - 0.5, gy = s[1] / G - 0.5;
        const x0 = Math.floor(gx), y0 = Math.floor(gy), fx = gx - x0, fy = gy - y0;
        for (const [dx, dy, wgt] of [[0, 0, (1 - fx) * (1 - fy)], [1, 0, fx * (1 - fy)], [0, 1, (1 - fx) * fy], [1, 1, fx * fy]]) {
          const x = x0 + dx, y = y0 + dy;
          if (x < 0 || y < 0 || x >= gw || y >= gh) continue;
          const o = 3 * (y * gw + x), k = weight * wgt / 255;
          glowBuf[o] += R * k;
          glowBuf[o + 1] += Gr * k;
          glowBuf[o + 2] += B * k;
        }
      }
    };
    for (const [z, i] of order) {
      const leds = scene.byFace[i];
      ctx.globalAlpha = 0.6;
      drawLeds(leds, false);
      if (z > 0) {
        const [a, b, d] = scene.faces[i].map((v) => verts[v]);
        const corner = scene.vertices[scene.faces[i][0]];
        const look = dot(scene.faceNormals[i], norm(sub(c.eye, corner)));
        const l = look > 0 ? 20 + 36 * look : 12 - 5 * look; // headlight on the front, dark back
        ctx.globalAlpha = 0.9;
        ctx.fillStyle = `rgb(${l | 0},${(l * 1.04) | 0},${(l * 1.12) | 0})`;
        ctx.strokeStyle = ctx.fillStyle;
        ctx.beginPath();
        ctx.moveTo(a[0], a[1]);
        ctx.lineTo(b[0], b[1]);
        ctx.lineTo(d[0], d[1]);
        ctx.closePath();
        ctx.fill();
        ctx.stroke(); // closes the hairline gaps between neighbours
      }
      ctx.globalAlpha = 1;
      drawLeds(leds, true);
    }
    const loose = scene.loose.slice().sort((i, j) =>
      dot(sub(scene.positions[j], c.eye), c.fwd) - dot(sub(scene.positions[i], c.eye), c.fwd));
    ctx.globalAlpha = 0.6;
    drawLeds(loose, false);
    ctx.globalAlpha = 1;
    drawLeds(loose, true);
    // the glow: blur to about the LED spacing on screen, then add
    const zc = cam.dist * scene.radius;
    const br = Math.max(1, Math.min(12, Math.round(0.5 * c.focal * scene.glow / zc / G)));
    blur(glowBuf, glowTmp, gw, gh, br);
    // one LED's glow peaks at 0.8 of its colour, and a surface full of them at about 1 (the
    // glow buffer holds G² / spacing² LEDs per pixel there)
    const sp = c.focal * scene.glow / 0.9 / zc;
    const k = 255 * Math.min(0.8 * gain(br), (sp * sp) / (G * G)), px = glowImg.data;
    for (let i = 0, j = 0; i < glowBuf.length; i += 3, j += 4) {
      px[j] = glowBuf[i] * k;
      px[j + 1] = glowBuf[i + 1] * k;
      px[j + 2] = glowBuf[i + 2] * k;
      px[j + 3] = 255;
    }
    glowCtx.putImageData(glowImg, 0, 0);
    ctx.globalCompositeOperation = 'lighter';
    ctx.imageSmoothingEnabled = true;
    ctx.drawImage(glowCanvas, 0, 0, gw, gh, 0, 0, gw * G, gh * G);
    ctx.globalCompositeOperation = 'source-over';
    drawn++;
    drawMs = drawn === 1 ? performance.now() - t0 : 0.9 * drawMs + 0.1 * (performance.now() - t0);
    if (onDraw) onDraw({ leds: count, drawn, drawms: drawMs.toFixed(2) });
  }

  // ---------------------------------------------------------------- input

  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    cam.yaw -= (e.clientX - drag.x) * 0.008;
    cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + (e.clientY - drag.y) * 0.008));
    drag = { x: e.clientX, y: e.clientY };
    dirty = true;
  });
  const release = () => { drag = null; };
  canvas.addEventListener('pointerup', release);
  canvas.addEventListener('pointercancel', release);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    cam.dist = Math.max(1.1, Math.min(20, cam.dist * Math.exp(e.deltaY * 0.001)));
    dirty = true;
  }, { passive: false });
  canvas.addEventListener('dblclick', () => { Object.assign(cam, HOME); dirty = true; });
  window.addEventListener('resize', () => { dirty = true; });

  function loop() {
    if (dirty && scene) {
      dirty = false;
      draw();
    }
    requestAnimationFrame(loop);
  }
  requestAnimationFrame(loop);
  return {
    setScene(m) { scene = prepare(m); dirty = true; },
    setRgb(bytes) { rgb = bytes; dirty = true; },
    scene() { return scene; },
    home() { Object.assign(cam, HOME); dirty = true; },
  };
  }

  // A scene from an LED map file (pcbend-ledmap-2), as `/map` would serve it.
  function sceneOfLedMap(m, name) {
    return {
      name,
      leds: m.leds.length,
      positions: m.leds.map((l) => l.position),
      normals: m.leds.map((l) => l.normal),
      led_faces: m.leds.map((l) => l.face),
      vertices: m.mesh.vertices,
      faces: m.mesh.faces,
      face_normals: m.mesh.normals,
    };
  }

  return { create, sceneOfLedMap };
})();
