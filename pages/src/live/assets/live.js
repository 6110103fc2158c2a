// The live page: the state so far from /state.json, then the run's events
// from /events (server-sent), drawn at most once per animation frame.
"use strict";

// One colour per robot, by id (none of them a LED's red or green).
const PALETTE = ["#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"];
const TRAIL = 600;
const TRACE = 600;

const live = {
  scene: null,
  frame: null,
  status: "",
  trails: {},
  odor: {},
  wind: {},
  devices: null,
  thumbnails: {},
};

function colour(id) {
  return PALETTE[((id % PALETTE.length) + PALETTE.length) % PALETTE.length];
}

function bounded(list, point, limit) {
  list.push(point);
  if (list.length > limit) list.splice(0, list.length - limit);
}

function $(id) {
  return document.getElementById(id);
}

let drawPending = false;
function redraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => {
    drawPending = false;
    drawHeader();
    drawArena();
    drawRobots();
    drawDevices();
    drawTraces();
  });
}

function drawHeader() {
  const scene = live.scene;
  if (scene && scene.title) $("title").textContent = scene.title;
  $("status").textContent = live.status;
  const f = live.frame;
  if (!f) return;
  $("t").textContent = f.t.toFixed(1) + " s";
  $("frame").textContent = String(f.frame);
  $("rate").textContent = f.frames_per_second.toFixed(1) + " frames/s";
  $("latency").textContent = f.latency_ms.toFixed(1) + " ms";
  const dropped = $("dropped");
  dropped.replaceChildren();
  for (const d of f.dropped) {
    const li = document.createElement("li");
    li.className = "dropped-camera";
    li.textContent = d.camera + " at frame " + d.frame + ": " + d.reason;
    dropped.appendChild(li);
  }
  if (!f.dropped.length) {
    const li = document.createElement("li");
    li.textContent = "none";
    dropped.appendChild(li);
  }
  f.pairs.forEach((n, k) => {
    const caption = document.querySelector('.camera[data-camera="' + k + '"] .pairs');
    if (caption) caption.textContent = n + (n === 1 ? " pair" : " pairs");
  });
}

// The arena: x along the canvas, y up; metres to pixels.
function arenaView(canvas) {
  const arena = live.scene ? live.scene.arena : { length_m: 16, width_m: 4 };
  const margin = 14;
  const width = canvas.clientWidth || canvas.width;
  const scale = (width - 2 * margin) / arena.length_m;
  const height = Math.round(arena.width_m * scale + 2 * margin);
  return {
    arena,
    scale,
    width: Math.round(width),
    height,
    px: (x) => margin + x * scale,
    py: (y) => margin + (arena.width_m - y) * scale,
  };
}

function drawArena() {
  const canvas = $("arena");
  const v = arenaView(canvas);
  if (canvas.width !== v.width || canvas.height !== v.height) {
    canvas.width = v.width;
    canvas.height = v.height;
  }
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.fillStyle = "#eef1f4";
  g.fillRect(v.px(0), v.py(v.arena.width_m), v.arena.length_m * v.scale, v.arena.width_m * v.scale);
  g.strokeStyle = "#455a64";
  g.lineWidth = 2;
  g.strokeRect(v.px(0), v.py(v.arena.width_m), v.arena.length_m * v.scale, v.arena.width_m * v.scale);
  // Metre ticks along the tunnel, the wind's direction marked.
  g.fillStyle = "#78909c";
  g.font = "10px sans-serif";
  for (let x = 0; x <= v.arena.length_m; x += 1) {
    g.fillRect(v.px(x), v.py(0), 1, 4);
  }
  g.fillText("wind →", v.px(v.arena.length_m) - 44, v.py(v.arena.width_m) - 3);
  const scene = live.scene;
  if (scene) {
    for (const o of scene.obstacles) {
      g.fillStyle = "#90a4ae";
      if (o.shape === "cylinder") {
        g.beginPath();
        g.arc(v.px(o.x_m), v.py(o.y_m), o.radius_m * v.scale, 0, 2 * Math.PI);
        g.fill();
      } else if (o.shape === "rectangle") {
        g.save();
        g.translate(v.px(o.x_m), v.py(o.y_m));
        g.rotate((-(o.angle_deg || 0) * Math.PI) / 180);
        g.fillRect((-o.length_m / 2) * v.scale, (-o.width_m / 2) * v.scale, o.length_m * v.scale, o.width_m * v.scale);
        g.restore();
      }
    }
    if (scene.source) {
      const s = scene.source;
      g.beginPath();
      g.arc(v.px(s.x), v.py(s.y), Math.max(4, s.radius_m * v.scale), 0, 2 * Math.PI);
      g.fillStyle = "rgba(255, 193, 7, 0.5)";
      g.fill();
      g.strokeStyle = "#f57f17";
      g.lineWidth = 1;
      g.stroke();
    }
  }
  for (const [id, trail] of Object.entries(live.trails)) {
    if (trail.length < 2) continue;
    g.beginPath();
    trail.forEach(([x, y], i) => (i ? g.lineTo(v.px(x), v.py(y)) : g.moveTo(v.px(x), v.py(y))));
    g.strokeStyle = colour(Number(id));
    g.globalAlpha = 0.6;
    g.lineWidth = 2;
    g.stroke();
    g.globalAlpha = 1;
  }
  const robots = live.frame ? live.frame.robots : [];
  const radius = Math.max(7, 0.06 * v.scale);
  for (const r of robots) {
    const [x, y] = [v.px(r.x), v.py(r.y)];
    g.beginPath();
    g.arc(x, y, radius, 0, 2 * Math.PI);
    g.fillStyle = colour(r.id);
    g.fill();
    g.beginPath();
    g.moveTo(x, y);
    g.lineTo(x + 2 * radius * Math.cos(r.heading), y - 2 * radius * Math.sin(r.heading));
    g.strokeStyle = "#263238";
    g.lineWidth = 2;
    g.stroke();
    g.fillStyle = "#263238";
    g.font = "bold 12px sans-serif";
    g.fillText(String(r.id), x + radius + 2, y - radius - 2);
  }
}

// The robots' legend: every robot seen, its colour and latest place.
function drawRobots() {
  const ids = new Set(Object.keys(live.trails).map(Number));
  for (const id of Object.keys(live.odor)) ids.add(Number(id));
  const now = new Map((live.frame ? live.frame.robots : []).map((r) => [r.id, r]));
  const list = $("robots");
  list.replaceChildren();
  for (const id of [...ids].sort((a, b) => a - b)) {
    const li = document.createElement("li");
    li.className = "robot";
    li.dataset.robot = String(id);
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = colour(id);
    li.appendChild(swatch);
    const r = now.get(id);
    li.appendChild(document.createTextNode("robot " + id + (r ? " (" + r.x.toFixed(2) + ", " + r.y.toFixed(2) + ") m" : " not seen")));
    list.appendChild(li);
  }
}

function drawDevices() {
  const d = live.devices;
  if (!d) return;
  const pump = $("pump");
  if (d.pump) {
    const p = d.pump;
    pump.dataset.running = String(p.running);
    pump.textContent = p.running
      ? "on, " + p.speed_percent.toFixed(1) + " %" + (p.flow_l_min != null ? ", " + p.flow_l_min.toFixed(2) + " l/min" : "")
      : "off";
  }
  const trigger = $("trigger");
  if (d.trigger) {
    const t = d.trigger;
    trigger.dataset.enabled = String(t.enabled);
    trigger.textContent = (t.enabled ? "enabled" : "disabled") + ", every " + t.interval_ms + " ms, " + t.pulses + " pulses";
  }
}

// Per robot a small plot: its odor readings (line) and its wind sensor's
// angle (dots, -180..180 degrees on the right axis) against time.
function drawTraces() {
  const traces = $("traces");
  const ids = new Set([...Object.keys(live.odor), ...Object.keys(live.wind)].map(Number));
  for (const id of [...ids].sort((a, b) => a - b)) {
    let figure = traces.querySelector('.trace[data-robot="' + id + '"]');
    if (!figure) {
      figure = document.createElement("figure");
      figure.className = "trace";
      figure.dataset.robot = String(id);
      const canvas = document.createElement("canvas");
      canvas.width = 300;
      canvas.height = 90;
      figure.appendChild(canvas);
      const caption = document.createElement("figcaption");
      figure.appendChild(caption);
      traces.appendChild(figure);
    }
    const odor = live.odor[id] || [];
    const wind = live.wind[id] || [];
    figure.dataset.odorPoints = String(odor.length);
    figure.dataset.windPoints = String(wind.length);
    const last = odor.length ? odor[odor.length - 1][1].toFixed(1) : "–";
    const angle = wind.length ? ((wind[wind.length - 1][1] * 180) / Math.PI).toFixed(0) + "°" : "–";
    figure.querySelector("figcaption").textContent = "robot " + id + ": odor " + last + ", wind " + angle;
    const canvas = figure.querySelector("canvas");
    const g = canvas.getContext("2d");
    g.clearRect(0, 0, canvas.width, canvas.height);
    const times = odor.map((p) => p[0]).concat(wind.map((p) => p[0]));
    if (!times.length) continue;
    const t1 = Math.max(...times);
    const t0 = Math.min(Math.min(...times), t1 - 1);
    const tx = (t) => 4 + ((t - t0) / (t1 - t0)) * (canvas.width - 8);
    if (odor.length) {
      const values = odor.map((p) => p[1]);
      let lo = Math.min(...values);
      let hi = Math.max(...values);
      if (hi - lo < 1e-9) [lo, hi] = [lo - 1, hi + 1];
      const oy = (v) => canvas.height - 4 - ((v - lo) / (hi - lo)) * (canvas.height - 8);
      g.beginPath();
      odor.forEach(([t, v], i) => (i ? g.lineTo(tx(t), oy(v)) : g.moveTo(tx(t), oy(v))));
      g.strokeStyle = colour(id);
      g.lineWidth = 1.5;
      g.stroke();
    }
    g.fillStyle = "#607d8b";
    for (const [t, a] of wind) {
      const y = canvas.height / 2 - (a / Math.PI) * (canvas.height / 2 - 4);
      g.fillRect(tx(t) - 1, y - 1, 2, 2);
    }
  }
}

// A camera's figure: its thumbnail with the LED pairs drawn over it.
function cameraFigure(k) {
  const cameras = $("cameras");
  let figure = cameras.querySelector('.camera[data-camera="' + k + '"]');
  if (figure) return figure;
  figure = document.createElement("figure");
  figure.className = "camera";
  figure.dataset.camera = String(k);
  const frame = document.createElement("div");
  frame.className = "frame";
  const img = document.createElement("img");
  img.className = "thumb";
  img.alt = "camera " + k;
  const overlay = document.createElement("canvas");
  overlay.className = "overlay";
  frame.append(img, overlay);
  const caption = document.createElement("figcaption");
  const name = document.createElement("span");
  name.className = "name";
  const scene = live.scene;
  name.textContent = scene && scene.cameras[k] ? scene.cameras[k].name : "camera " + k;
  const pairs = document.createElement("span");
  pairs.className = "pairs";
  caption.append(name, " · ", pairs);
  figure.append(frame, caption);
  cameras.appendChild(figure);
  img.addEventListener("load", () => {
    img.dataset.loaded = String(img.naturalWidth > 0);
    drawOverlay(figure);
  });
  return figure;
}

function drawOverlay(figure) {
  const img = figure.querySelector("img");
  const view = live.thumbnails[figure.dataset.camera];
  const overlay = figure.querySelector("canvas");
  if (!view || !img.naturalWidth) return;
  overlay.width = img.clientWidth;
  overlay.height = img.clientHeight;
  const s = overlay.width / view.width;
  const g = overlay.getContext("2d");
  g.clearRect(0, 0, overlay.width, overlay.height);
  g.lineWidth = 1.5;
  for (const [rx, ry, gx, gy] of view.pairs) {
    g.beginPath();
    g.moveTo(rx * s, ry * s);
    g.lineTo(gx * s, gy * s);
    g.strokeStyle = "#ffffff";
    g.stroke();
    for (const [x, y, c] of [[rx, ry, "#ff1744"], [gx, gy, "#00e676"]]) {
      g.beginPath();
      g.arc(x * s, y * s, 4, 0, 2 * Math.PI);
      g.strokeStyle = c;
      g.stroke();
    }
  }
}

function showThumbnail(view) {
  live.thumbnails[view.camera] = view;
  const figure = cameraFigure(view.camera);
  figure.querySelector("img").src = "/camera/" + view.camera + "?" + view.seq;
}

function showScene(scene) {
  live.scene = scene;
  scene.cameras.forEach((c, k) => {
    const figure = cameraFigure(k);
    figure.querySelector(".name").textContent = c.name;
  });
  redraw();
}

function showFrame(frame) {
  live.frame = frame;
  for (const r of frame.robots) {
    bounded((live.trails[r.id] = live.trails[r.id] || []), [r.x, r.y], TRAIL);
  }
  redraw();
}

function listen() {
  const connection = $("connection");
  const events = new EventSource("/events");
  events.onopen = () => {
    connection.dataset.state = "open";
    connection.textContent = "live";
  };
  events.onerror = () => {
    // The run ended or the server went; the browser retries by itself.
    connection.dataset.state = "closed";
    connection.textContent = "not connected";
  };
  const on = (name, f) => events.addEventListener(name, (e) => f(JSON.parse(e.data)));
  on("scene", showScene);
  on("frame", showFrame);
  on("thumbnail", showThumbnail);
  on("ended", (text) => {
    live.status = text;
    events.close();
    connection.dataset.state = "ended";
    connection.textContent = "run ended";
    redraw();
  });
  on("status", (text) => {
    live.status = text;
    redraw();
  });
  on("devices", (d) => {
    live.devices = d;
    redraw();
  });
  on("odor", ([robot, point]) => {
    bounded((live.odor[robot] = live.odor[robot] || []), point, TRACE);
    redraw();
  });
  on("wind", ([robot, point]) => {
    bounded((live.wind[robot] = live.wind[robot] || []), point, TRACE);
    redraw();
  });
}

fetch("/state.json")
  .then((r) => r.json())
  .then((state) => {
    live.status = state.status;
    live.trails = state.trails;
    live.odor = state.odor;
    live.wind = state.wind;
    live.devices = state.devices;
    showScene(state.scene);
    if (state.frame) showFrame(state.frame);
    for (const view of state.thumbnails) showThumbnail(view);
    document.body.dataset.state = "loaded";
    // A run that is over sends nothing more.
    if (state.ended) {
      $("connection").dataset.state = "ended";
      $("connection").textContent = "run ended";
    } else {
      listen();
    }
  })
  .catch((e) => {
    $("status").textContent = "cannot read the run's state: " + e;
  });

window.addEventListener("resize", redraw);
