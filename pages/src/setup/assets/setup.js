// The camera setup page: per camera the annotated frame (the server draws
// the LEDs, the blobs turned away, the ROI and the mask), the detector's
// settings (each change posted, the frame redrawn with it), mask shapes
// painted on the image, one frame slider for all recorded cameras, save.
'use strict';

const page = { frame: 0, last: null, cameras: [] };

async function api(path, body) {
  const options = body === undefined ? {} : {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(body),
  };
  const response = await fetch(path, options);
  const text = await response.text();
  let json = null;
  try { json = JSON.parse(text); } catch (e) { json = { error: text }; }
  if (!response.ok) throw new Error((json && json.error) || response.statusText);
  return json;
}

function field(camera, name) {
  return camera.form.elements[name];
}

function showSettings(camera, s) {
  field(camera, 'threshold').value = s.threshold;
  field(camera, 'min_area_px').value = s.min_area_px;
  field(camera, 'max_area_px').value = s.max_area_px;
  field(camera, 'min_compactness').value = s.min_compactness;
  const roi = s.roi || [0, 0, camera.width, camera.height];
  field(camera, 'roi_on').checked = s.roi !== null;
  ['roi_x', 'roi_y', 'roi_w', 'roi_h'].forEach((n, i) => { field(camera, n).value = roi[i]; });
}

function readSettings(camera) {
  const number = (n) => Number(field(camera, n).value);
  return {
    threshold: number('threshold'),
    min_area_px: number('min_area_px'),
    max_area_px: number('max_area_px'),
    min_compactness: number('min_compactness'),
    roi: field(camera, 'roi_on').checked
      ? ['roi_x', 'roi_y', 'roi_w', 'roi_h'].map(number)
      : null,
  };
}

function showBlobs(camera, blobs) {
  const why = {};
  blobs.rejected.forEach((b) => { why[b.reason] = (why[b.reason] || 0) + 1; });
  const reasons = Object.keys(why).map((r) => `${why[r]} ${r.replace('_', ' ')}`).join(', ');
  const counts = camera.counts;
  counts.dataset.frame = blobs.frame;
  counts.dataset.red = blobs.red;
  counts.dataset.green = blobs.green;
  counts.dataset.rejected = blobs.rejected.length;
  const s = blobs.settings;
  counts.dataset.threshold = s.threshold;
  counts.textContent = `frame ${blobs.frame}, threshold ${s.threshold}, `
    + `${s.min_area_px}-${s.max_area_px} px, compactness ${s.min_compactness}: ${blobs.red} red, ${blobs.green} green LEDs; `
    + `${blobs.rejected.length} turned away${reasons ? ` (${reasons})` : ''}`;
  const rows = blobs.accepted.concat(blobs.rejected).map((b) => {
    const tr = document.createElement('tr');
    tr.className = b.reason ? 'rejected' : b.colour;
    [b.colour, b.x.toFixed(1), b.y.toFixed(1), b.area, b.compactness.toFixed(2), b.why || 'LED']
      .forEach((v) => { const td = document.createElement('td'); td.textContent = v; tr.appendChild(td); });
    return tr;
  });
  camera.table.replaceChildren(...rows);
  camera.error.textContent = '';
}

function showImage(camera, frame) {
  camera.version += 1;
  camera.img.src = `/api/cameras/${camera.index}/image.jpg?frame=${frame}&v=${camera.version}`;
}

async function refresh(camera) {
  try {
    const blobs = await api(`/api/cameras/${camera.index}/blobs?frame=${page.frame}`);
    showBlobs(camera, blobs);
    showImage(camera, blobs.frame);
  } catch (e) {
    camera.error.textContent = e.message;
  }
}

async function post(camera, what, body) {
  try {
    const blobs = await api(`/api/cameras/${camera.index}/${what}?frame=${page.frame}`, body);
    showBlobs(camera, blobs);
    showImage(camera, blobs.frame);
  } catch (e) {
    camera.error.textContent = e.message;
  }
}

// Image pixels of a pointer event on the drawing layer.
function pixel(camera, event) {
  const box = camera.canvas.getBoundingClientRect();
  return [
    (event.clientX - box.left) * camera.width / box.width,
    (event.clientY - box.top) * camera.height / box.height,
  ];
}

function drawShape(camera, points, closed) {
  const g = camera.canvas.getContext('2d');
  g.clearRect(0, 0, camera.canvas.width, camera.canvas.height);
  if (points.length === 0) return;
  g.strokeStyle = '#ff0';
  g.fillStyle = 'rgba(40, 40, 120, 0.4)';
  g.lineWidth = Math.max(1, camera.width / 400);
  g.beginPath();
  g.moveTo(points[0][0], points[0][1]);
  points.slice(1).forEach((p) => g.lineTo(p[0], p[1]));
  if (closed) { g.closePath(); g.fill(); }
  g.stroke();
}

function mode(camera) {
  return camera.form.querySelector('input[name=mode]:checked').value;
}

function wireMask(camera) {
  let start = null;
  let corners = [];
  const canvas = camera.canvas;
  canvas.addEventListener('pointerdown', (e) => {
    if (mode(camera) === 'rectangle') { start = pixel(camera, e); canvas.setPointerCapture(e.pointerId); }
  });
  canvas.addEventListener('pointermove', (e) => {
    if (start) {
      const [x, y] = pixel(camera, e);
      drawShape(camera, [start, [x, start[1]], [x, y], [start[0], y]], true);
    }
  });
  canvas.addEventListener('pointerup', (e) => {
    if (!start) return;
    const [x, y] = pixel(camera, e);
    const shape = {
      kind: 'rectangle',
      x: Math.min(x, start[0]), y: Math.min(y, start[1]),
      width: Math.abs(x - start[0]), height: Math.abs(y - start[1]),
    };
    start = null;
    drawShape(camera, [], false);
    if (shape.width >= 2 && shape.height >= 2) post(camera, 'mask', { shapes: [shape] });
  });
  canvas.addEventListener('click', (e) => {
    if (mode(camera) !== 'polygon') return;
    corners.push(pixel(camera, e));
    drawShape(camera, corners, false);
  });
  canvas.addEventListener('dblclick', () => {
    if (mode(camera) !== 'polygon') return;
    // The double click's own two clicks added one corner twice.
    corners.pop();
    const points = corners;
    corners = [];
    drawShape(camera, [], false);
    if (points.length >= 3) post(camera, 'mask', { shapes: [{ kind: 'polygon', points }] });
  });
  camera.form.querySelector('.clear-mask').addEventListener('click', () => post(camera, 'mask', { clear: true }));
}

function addCamera(summary) {
  const node = document.getElementById('camera').content.firstElementChild.cloneNode(true);
  const camera = {
    index: summary.index,
    name: summary.name,
    live: summary.live,
    width: summary.width,
    height: summary.height,
    version: 0,
    node,
    img: node.querySelector('img'),
    canvas: node.querySelector('canvas'),
    counts: node.querySelector('.counts'),
    form: node.querySelector('form'),
    error: node.querySelector('.error'),
    table: node.querySelector('table.blobs tbody'),
  };
  node.id = `camera-${summary.index}`;
  node.dataset.camera = summary.name;
  node.querySelector('h2').textContent = `${summary.name} — ${summary.input}${summary.live ? ' (live)' : ''} — ${summary.width}×${summary.height}`;
  camera.canvas.width = summary.width;
  camera.canvas.height = summary.height;
  camera.img.addEventListener('load', () => {
    camera.img.dataset.loaded = `${camera.img.naturalWidth}x${camera.img.naturalHeight}`;
  });
  showSettings(camera, summary.settings);
  let pending = null;
  const changed = () => {
    clearTimeout(pending);
    pending = setTimeout(() => post(camera, 'settings', readSettings(camera)), 150);
  };
  camera.form.addEventListener('input', (e) => { if (e.target.name !== 'mode') changed(); });
  camera.form.addEventListener('submit', (e) => e.preventDefault());
  wireMask(camera);
  document.getElementById('cameras').appendChild(node);
  page.cameras.push(camera);
  return camera;
}

function goTo(frame) {
  const last = page.last === null ? frame : page.last;
  page.frame = Math.max(0, Math.min(frame, last));
  document.getElementById('frame').value = page.frame;
  document.getElementById('frame-number').textContent = `frame ${page.frame}`;
  page.cameras.forEach((c) => { if (!c.live) refresh(c); });
}

async function start() {
  const session = await api('/api/session');
  document.getElementById('manifest').textContent = session.manifest;
  session.cameras.forEach(addCamera);
  const known = session.cameras.filter((c) => !c.live && c.frames !== null).map((c) => c.frames);
  page.last = known.length ? Math.max(0, Math.min(...known) - 1) : null;
  const slider = document.getElementById('frame');
  if (page.last === null) {
    slider.max = 1000000;
  } else {
    slider.max = page.last;
  }
  slider.addEventListener('input', () => goTo(Number(slider.value)));
  document.getElementById('previous').addEventListener('click', () => goTo(page.frame - 1));
  document.getElementById('next').addEventListener('click', () => goTo(page.frame + 1));
  document.getElementById('save').addEventListener('click', async () => {
    const out = document.getElementById('saved');
    try {
      const saved = await api('/api/save', {});
      out.textContent = `saved ${saved.manifest}` + (saved.backup ? ` (the old one kept as ${saved.backup})` : '')
        + (saved.masks.length ? `; masks ${saved.masks.join(', ')}` : '');
    } catch (e) {
      out.textContent = `not saved: ${e.message}`;
    }
  });
  // A link may name its frame: /?frame=N.
  const asked = Number(new URLSearchParams(window.location.search).get('frame'));
  goTo(Number.isFinite(asked) ? asked : 0);
  page.cameras.forEach((c) => { if (c.live) refresh(c); });
  // Devices: their newest frame, once a second.
  if (page.cameras.some((c) => c.live)) {
    setInterval(() => page.cameras.forEach((c) => { if (c.live) refresh(c); }), 1000);
  }
}

start().catch((e) => {
  document.getElementById('cameras').textContent = `cannot load the session: ${e.message}`;
});
