// The map page: an editor of the field's polygons and points on a Leaflet map, the settings
// panel, and the plan the server sends back, re-planned whenever anything changes.
"use strict";

const STORE = "sprayplan.page";          // localStorage: settings and the drawn field
const PLAN_DELAY_MS = 250;               // debounce: plan once the operator pauses
const DRAG_DELAY_MS = 60;                // while dragging: quick plans, no ArduCopter model
const ROLE_STYLE = {
  field: { color: "#1f77b4", weight: 2, dashArray: "6 4", fill: false },
  hole: { color: "#444", weight: 2, fillColor: "#888", fillOpacity: 0.35 },
  "no-spray": { color: "#d62728", weight: 1.5, fillColor: "#d62728", fillOpacity: 0.12, dashArray: "2 3" },
};
const PLAN_STYLE = {
  eroded: { color: "#d62728", weight: 1, dashArray: "1 4", fill: false },
  wetted: { stroke: false, fillColor: "#2ca02c", fillOpacity: 0.2 },
  dry: { stroke: false, fillColor: "#ff0000", fillOpacity: 0.75 },
  unreachable: { color: "#ff0000", weight: 0.5, fillColor: "#ff0000", fillOpacity: 0.25 },
  "off-target": { stroke: false, fillColor: "#ff7f0e", fillOpacity: 0.6 },
  transit: { color: "#555", weight: 1.2, dashArray: "5 4" },
};
const FLIGHT_COLOURS = ["#000000", "#1f77b4", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"];
const FIGURES = [
  ["path_length_m", "path length", (v) => `${v.toFixed(1)} m`],
  ["flown_time_s", "flight time (ArduCopter model)", (v) => `${v.toFixed(0)} s`],
  ["flight_time_s", "flight time (planning model)", (v) => `${v.toFixed(0)} s`],
  ["coverage_field", "coverage of field", (v) => v.toFixed(4)],
  ["coverage_reachable", "reachable coverage", (v) => v.toFixed(4)],
  ["flown_coverage_reachable", "flown reachable coverage", (v) => v.toFixed(4)],
  ["excursion_outside_field_m", "excursion outside field", (v) => `${v.toFixed(3)} m`],
  ["excursion_outside_eroded_m", "excursion outside eroded field", (v) => `${v.toFixed(3)} m`],
  ["off_target_area_m2", "off-target area", (v) => `${v.toFixed(2)} m²`],
  ["line_spacing_m", "line spacing", (v) => `${v.toFixed(2)} m`],
  ["dose_cv_reachable", "dose CV", (v) => `${(100 * v).toFixed(1)} %`],
  ["dose_cv_interior", "dose CV, interior", (v) => `${(100 * v).toFixed(1)} %`],
  ["dose_under_dosed", "under half the dose", (v) => `${(100 * v).toFixed(2)} %`],
  ["dose_over_dosed", "over 1.5 x the dose", (v) => `${(100 * v).toFixed(2)} %`],
  ["liquid_l", "liquid", (v) => `${v.toFixed(2)} L`],
  ["field_area_m2", "area to spray", (v) => `${(v / 1e4).toFixed(4)} ha`],
  ["missions", "missions", (v) => `${v}`],
];

// A server listening beyond this computer prints its address with a token; every request
// carries it back.
const TOKEN = new URLSearchParams(window.location.search).get("token");

function api(url, options = {}) {
  const headers = { ...(options.headers || {}) };
  if (TOKEN) headers["X-Sprayplan-Token"] = TOKEN;
  return fetch(url, { ...options, headers });
}

// A JSON request to the server (``signal``: to abort it for a newer one).
function postJSON(url, body, signal = undefined) {
  return api(url, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body), signal });
}

const $ = (selector) => document.querySelector(selector);
const $$ = (selector) => Array.from(document.querySelectorAll(selector));

const page = {
  shapes: [],           // {role, ring: [[lat, lon], ...]}
  start: null,          // [lat, lon]
  refill: null,
  name: "field",
  mode: null,           // "draw:<role>", "point:start", "point:refill" or null
  draft: [],
  selected: -1,
  fileFields: [],
  planned: null,        // the last plan's answer
  sequence: 0,
  inflight: null,
  timer: null,
};

// --- the map -------------------------------------------------------------------------------

const map = L.map("map", { doubleClickZoom: false, zoomControl: true, maxZoom: 22 });
L.control.scale({ imperial: false, maxWidth: 160 }).addTo(map);

const Grid = L.GridLayer.extend({
  createTile(coords) {
    const tile = document.createElement("canvas");
    const size = this.getTileSize();
    tile.width = size.x;
    tile.height = size.y;
    const g = tile.getContext("2d");
    g.strokeStyle = "#d8d8d0";
    g.strokeRect(0, 0, size.x, size.y);
    return tile;
  },
});
new Grid({ maxZoom: 22, zIndex: 0 }).addTo(map);

const Legend = L.Control.extend({
  onAdd() {
    const box = L.DomUtil.create("div");
    box.id = "legend";
    box.innerHTML = [
      ['border-top: 2px solid #000', "spray leg"], ['border-top: 2px dashed #555', "transit (sprayer off)"],
      ["background: rgba(44,160,44,0.35)", "wetted"], ["background: #ff0000", "dry spot"],
      ["background: rgba(255,0,0,0.3)", "no footprint reaches"], ["background: #ff7f0e", "sprayed off target"],
      ["border-top: 2px dotted #d62728", "eroded field M'"],
    ].map(([style, label]) => `<div><i style="${style}"></i>${label}</div>`).join("");
    return box;
  },
});
new Legend({ position: "bottomleft" }).addTo(map);

const editLayer = L.layerGroup().addTo(map);
const planLayer = L.layerGroup().addTo(map);
const draftLayer = L.layerGroup().addTo(map);

function vertexIcon(kind) {
  const size = kind === "vertex" ? 12 : 8;
  return L.divIcon({ className: kind, iconSize: [size, size] });
}

// --- errors next to what caused them -----------------------------------------------------

function showError(where, message) {
  const box = $(`#error-${ERROR_BOXES[where] || where}`) || $("#error-request");
  box.textContent = message;
  if (where === "settings") {
    const named = /--([a-z-]+)/.exec(message);
    $$("#settings .wrong").forEach((e) => e.classList.remove("wrong"));
    const input = named && $(`#settings [name="${named[1]}"]`);
    if (input) input.classList.add("wrong");
  }
}

const ERROR_BOXES = { start: "field", refill: "field" };  // the points are set on the map

function clearErrors(...wheres) {
  for (const where of wheres) $(`#error-${ERROR_BOXES[where] || where}`).textContent = "";
  if (wheres.includes("settings")) $$("#settings .wrong").forEach((e) => e.classList.remove("wrong"));
}

async function errorOf(response) {
  try {
    const body = await response.json();
    return [body.where || "request", body.error || `the server answered ${response.status}`];
  } catch (_) {
    return ["request", `the server answered ${response.status} ${response.statusText}`];
  }
}

// --- settings ------------------------------------------------------------------------------

function footprintMode() {
  return $('input[name="footprint"]:checked').value;
}

function settings() {
  const mode = footprintMode();
  const result = {};
  for (const input of $$("#settings [name]")) {
    if (input.name === "footprint") continue;
    const only = input.closest("[data-footprint]");
    if (only && only.dataset.footprint !== mode) continue;
    if (input.type === "checkbox") {
      if (input.checked) result[input.name] = true;
    } else if (input.value.trim() !== "") {
      result[input.name] = input.value.trim();
    }
  }
  return result;
}

function showFootprintMode() {
  const mode = footprintMode();
  for (const row of $$("[data-footprint]")) row.hidden = row.dataset.footprint !== mode;
}

// --- persistence ---------------------------------------------------------------------------

function save() {
  const inputs = {};
  for (const input of $$("#settings [name]")) {
    if (input.type === "radio") { if (input.checked) inputs[input.name] = input.value; }
    else inputs[input.name] = input.type === "checkbox" ? input.checked : input.value;
  }
  const stored = { inputs, shapes: page.shapes, start: page.start, refill: page.refill, name: page.name,
    connect: $("#connect").value };
  localStorage.setItem(STORE, JSON.stringify(stored));
}

function restore() {
  let stored = null;
  try { stored = JSON.parse(localStorage.getItem(STORE) || "null"); } catch (_) { stored = null; }
  if (!stored) return false;
  for (const [name, value] of Object.entries(stored.inputs || {})) {
    for (const input of $$(`#settings [name="${name}"]`)) {
      if (input.type === "radio") input.checked = input.value === value;
      else if (input.type === "checkbox") input.checked = Boolean(value);
      else input.value = value;
    }
  }
  page.shapes = Array.isArray(stored.shapes) ? stored.shapes : [];
  page.start = stored.start || null;
  page.refill = stored.refill || null;
  page.name = stored.name || "field";
  $("#connect").value = stored.connect || "";
  return page.shapes.length > 0;
}

// --- the editor ----------------------------------------------------------------------------

function setMode(mode) {
  page.mode = mode;
  page.draft = [];
  draftLayer.clearLayers();
  $$("#toolbar button[data-draw], #toolbar button[data-point]").forEach((b) => {
    const own = b.dataset.draw ? `draw:${b.dataset.draw}` : `point:${b.dataset.point}`;
    b.classList.toggle("active", own === mode);
  });
  $("#finish").disabled = true;
  const words = {
    "draw:field": "click the field's corners; Finish (or Enter) closes it",
    "draw:hole": "click the obstacle's corners; Finish (or Enter) closes it",
    "draw:no-spray": "click the zone's corners; Finish (or Enter) closes it",
    "point:start": "click where the drone takes off and lands",
    "point:refill": "click where it refills and swaps batteries",
  };
  $("#mode").textContent = words[mode] || "drag a vertex to move it, a midpoint to add one; right-click a vertex to delete it";
  map.getContainer().style.cursor = mode ? "crosshair" : "";
}

function drawDraft() {
  draftLayer.clearLayers();
  if (!page.draft.length) return;
  const role = page.mode.split(":")[1];
  L.polyline(page.draft, { ...ROLE_STYLE[role], fill: false, dashArray: null }).addTo(draftLayer);
  page.draft.forEach((p) => L.marker(p, { icon: vertexIcon("vertex"), interactive: false }).addTo(draftLayer));
  $("#finish").disabled = page.draft.length < 3;
}

function finishShape() {
  if (!page.mode || !page.mode.startsWith("draw:") || page.draft.length < 3) return;
  const role = page.mode.split(":")[1];
  page.shapes.push({ role, ring: page.draft.slice() });
  setMode(null);
  changed();
}

function render() {
  editLayer.clearLayers();
  page.shapes.forEach((shape, index) => {
    const style = { ...ROLE_STYLE[shape.role], weight: (ROLE_STYLE[shape.role].weight || 2) + (index === page.selected ? 2 : 0) };
    const polygon = L.polygon(shape.ring, style).addTo(editLayer);
    polygon.on("click", (e) => {
      if (page.mode) return;              // a click while drawing is a vertex, handled by the map
      L.DomEvent.stopPropagation(e);
      page.selected = index;
      $("#delete-shape").disabled = false;
      render();
    });
    shape.ring.forEach((point, k) => {
      const vertex = L.marker(point, { icon: vertexIcon("vertex"), draggable: true, keyboard: false }).addTo(editLayer);
      vertex.on("drag", (e) => {
        const at = e.target.getLatLng();
        shape.ring[k] = [at.lat, at.lng];
        polygon.setLatLngs(shape.ring);
        schedulePlan(true);
      });
      vertex.on("dragend", () => changed());
      vertex.on("contextmenu", () => {
        shape.ring.splice(k, 1);
        if (shape.ring.length < 3) page.shapes.splice(index, 1);
        changed();
      });
      const next = shape.ring[(k + 1) % shape.ring.length];
      const middle = [(point[0] + next[0]) / 2, (point[1] + next[1]) / 2];
      const midpoint = L.marker(middle, { icon: vertexIcon("midpoint"), draggable: true, keyboard: false }).addTo(editLayer);
      let inserted = false;
      const insert = () => {
        if (!inserted) { shape.ring.splice(k + 1, 0, middle.slice()); inserted = true; }
      };
      midpoint.on("dragstart", insert);
      midpoint.on("drag", (e) => {
        const at = e.target.getLatLng();
        shape.ring[k + 1] = [at.lat, at.lng];
        polygon.setLatLngs(shape.ring);
        schedulePlan(true);
      });
      midpoint.on("dragend", () => changed());
      midpoint.on("click", () => { insert(); changed(); });
    });
  });
  for (const [key, colour, label] of [["start", "#2ca02c", "take-off / landing"], ["refill", "#ff7f0e", "refill"]]) {
    if (!page[key]) continue;
    const marker = L.circleMarker(page[key], { radius: 7, color: colour, fillOpacity: 0.9 }).addTo(editLayer);
    marker.bindTooltip(label);
    marker.on("contextmenu", () => { page[key] = null; changed(); });
  }
}

function changed() {
  save();
  render();
  schedulePlan();
}

map.on("click", (e) => {
  const at = [e.latlng.lat, e.latlng.lng];
  if (page.mode && page.mode.startsWith("draw:")) {
    page.draft.push(at);
    drawDraft();
  } else if (page.mode && page.mode.startsWith("point:")) {
    page[page.mode.split(":")[1]] = at;
    setMode(null);
    changed();
  } else if (page.selected >= 0) {
    page.selected = -1;
    $("#delete-shape").disabled = true;
    render();
  }
});

document.addEventListener("keydown", (e) => {
  if (e.target.matches("input, select")) return;
  if (e.key === "Enter") finishShape();
  if (e.key === "Escape") setMode(null);
});

$$("#toolbar button[data-draw]").forEach((b) => b.addEventListener("click", () => setMode(`draw:${b.dataset.draw}`)));
$$("#toolbar button[data-point]").forEach((b) => b.addEventListener("click", () => setMode(`point:${b.dataset.point}`)));
$("#finish").addEventListener("click", finishShape);
$("#delete-shape").addEventListener("click", () => {
  if (page.selected < 0) return;
  page.shapes.splice(page.selected, 1);
  page.selected = -1;
  $("#delete-shape").disabled = true;
  changed();
});
$("#clear").addEventListener("click", () => {
  page.shapes = [];
  page.start = page.refill = null;
  page.selected = -1;
  setMode(null);
  changed();
});

// --- files ---------------------------------------------------------------------------------

function useField(field) {
  page.name = field.name || "field";
  page.shapes = [
    ...field.fields.map((ring) => ({ role: "field", ring })),
    ...field.holes.map((ring) => ({ role: "hole", ring })),
    ...field.no_spray.map((ring) => ({ role: "no-spray", ring })),
  ];
  page.selected = -1;
  setMode(null);
  changed();
  fitToShapes();
}

function fitToShapes() {
  const points = page.shapes.flatMap((s) => s.ring);
  if (points.length) map.fitBounds(L.latLngBounds(points), { padding: [30, 30], maxZoom: 21 });
}

// A file's bytes to the server as ``endpoint?name=FILE&...``; its JSON answer, or null
// once the refusal is shown (in ``where``'s box, or the box the server names).
async function sendFile(endpoint, file, extra, where = null) {
  const query = new URLSearchParams({ name: file.name });
  for (const [key, value] of Object.entries(extra)) if (value) query.set(key, value);
  const response = await api(`${endpoint}?${query}`, {
    method: "POST", headers: { "Content-Type": "application/octet-stream" }, body: file,
  });
  if (response.ok) return response.json();
  const [named, message] = await errorOf(response);
  showError(where || named, message);
  return null;
}

async function readFile(file) {
  clearErrors("file");
  const answer = await sendFile("/api/read", file, { crs: $("#file-crs").value.trim() });
  if (!answer) return;
  const { fields } = answer;
  page.fileFields = fields;
  const choose = $("#choose-field");
  choose.innerHTML = "";
  fields.forEach((f, k) => choose.add(new Option(f.name, String(k))));
  $("#choose-row").hidden = fields.length < 2;
  useField(fields[0]);
}

$("#choose-field").addEventListener("change", (e) => useField(page.fileFields[Number(e.target.value)]));
$("#file-input").addEventListener("change", (e) => { if (e.target.files[0]) readFile(e.target.files[0]); e.target.value = ""; });

const mapBox = $("#map-box");
mapBox.addEventListener("dragover", (e) => { e.preventDefault(); document.body.classList.add("dropping"); });
mapBox.addEventListener("dragleave", () => document.body.classList.remove("dropping"));
mapBox.addEventListener("drop", (e) => {
  e.preventDefault();
  document.body.classList.remove("dropping");
  const file = e.dataTransfer && e.dataTransfer.files[0];
  if (file) readFile(file);
});

$("#drops-input").addEventListener("change", async (e) => {
  const file = e.target.files[0];
  e.target.value = "";
  if (!file) return;
  clearErrors("file", "settings");
  const fit = await sendFile("/api/fit", file, { altitude: $('#settings [name="altitude"]').value.trim() }, "settings");
  if (!fit) return;
  $('#settings [name="paraboloid"]').value = `${fit.a.toFixed(5)},${fit.b.toFixed(5)}`;
  $('#settings [name="altitude"]').value = fit.altitude_m.toFixed(3);
  save();
  schedulePlan();
});

// --- planning ------------------------------------------------------------------------------

function request() {
  const rings = (role) => page.shapes.filter((s) => s.role === role).map((s) => s.ring);
  return {
    field: { name: page.name, fields: rings("field"), holes: rings("hole"), no_spray: rings("no-spray") },
    start: page.start,
    refill: page.refill,
    settings: settings(),
  };
}

function schedulePlan(dragging = false) {
  clearTimeout(page.timer);
  page.timer = setTimeout(() => planNow(!dragging), dragging ? DRAG_DELAY_MS : PLAN_DELAY_MS);
}

async function planNow(flown = true) {
  if (!page.shapes.some((s) => s.role === "field")) {
    planLayer.clearLayers();
    page.planned = null;
    showPlan(null);
    $("#status").textContent = "draw or drop a field";
    return;
  }
  if (page.inflight) page.inflight.abort();   // a newer field makes the older answer moot
  const sequence = ++page.sequence;
  const controller = new AbortController();
  page.inflight = controller;
  $("#status").textContent = "planning…";
  const began = performance.now();
  let response;
  try {
    response = await postJSON("/api/plan", { ...request(), flown }, controller.signal);
  } catch (error) {
    if (error.name !== "AbortError") { showError("request", `the server does not answer (${error.message})`); $("#status").textContent = ""; }
    return;
  }
  if (sequence !== page.sequence) return;
  page.inflight = null;
  clearErrors("field", "settings", "request", "start", "refill");
  if (!response.ok) {
    const [where, message] = await errorOf(response);
    showError(where, message);
    planLayer.clearLayers();
    page.planned = null;
    showPlan(null);
    $("#status").textContent = "no plan";
    return;
  }
  page.planned = await response.json();
  drawPlan(page.planned);
  showPlan(page.planned);
  const spent = Math.round(performance.now() - began);
  $("#status").textContent = flown ? `planned in ${spent} ms` : `planned in ${spent} ms (ArduCopter model when the drag ends)`;
  document.body.dataset.plans = String(sequence);
}

function drawPlan(answer) {
  planLayer.clearLayers();
  const order = ["wetted", "unreachable", "dry", "off-target", "eroded", "transit", "spray", "start", "end"];
  const features = answer.layers.features.slice().sort((a, b) => order.indexOf(a.properties.role) - order.indexOf(b.properties.role));
  const flights = answer.figures.missions;
  for (const feature of features) {
    const role = feature.properties.role;
    if (!order.includes(role)) continue;    // the field and its zones are the editor's own
    const colour = FLIGHT_COLOURS[flights > 1 ? (feature.properties.flight - 1) % FLIGHT_COLOURS.length : 0];
    const layer = L.geoJSON(feature, {
      interactive: false,
      style: () => (role === "spray" ? { color: colour, weight: 2 } : PLAN_STYLE[role]),
      pointToLayer: (f, at) => L.circleMarker(at, {
        radius: 5, color: role === "start" ? "#2ca02c" : "#9467bd", fillOpacity: role === "start" ? 0.9 : 0, weight: 2,
      }),
    });
    layer.addTo(planLayer);
  }
}

function cells(row, values, classes = []) {
  values.forEach((v, k) => {
    const cell = row.insertCell();
    cell.textContent = v;
    if (classes[k]) cell.className = classes[k];
  });
}

function showPlan(answer) {
  const figures = $("#figures"), sorties = $("#sorties"), parameters = $("#parameters"), notes = $("#notes");
  figures.innerHTML = sorties.innerHTML = parameters.innerHTML = notes.innerHTML = "";
  $("#downloads").querySelectorAll("button").forEach((b) => { b.disabled = !answer; });
  $("#upload").disabled = !answer;
  if (!answer) return;
  cells(figures.insertRow(), ["method", answer.method], ["", "value"]);
  cells(figures.insertRow(), ["footprint radius", `${answer.radius_m.toFixed(3)} m at ${answer.altitude_m} m`], ["", "value"]);
  for (const [key, label, show] of FIGURES) {
    const value = answer.figures[key];
    if (value === null || value === undefined) continue;
    const row = figures.insertRow();
    row.dataset.figure = key;
    cells(row, [label, show(value)], ["", "value"]);
  }
  for (const note of answer.notes) notes.appendChild(document.createElement("li")).textContent = note;
  if (answer.sorties.length) {
    cells(sorties.insertRow(), ["sortie", "liquid", "time", "distance"]);
    for (const s of answer.sorties) {
      const row = sorties.insertRow();
      row.style.color = FLIGHT_COLOURS[(s.flight - 1) % FLIGHT_COLOURS.length];
      cells(row, [s.flight, `${s.liquid_l.toFixed(2)} L`, `${Math.floor(s.time_s / 60)}:${String(Math.round(s.time_s % 60)).padStart(2, "0")}`, `${s.distance_m.toFixed(0)} m`],
        ["", "value", "value", "value"]);
    }
  }
  for (const p of answer.parameters) {
    cells(parameters.insertRow(), [p.name, p.value], ["", "value"]);
    const why = parameters.insertRow().insertCell();
    why.colSpan = 2;
    why.className = "why";
    why.textContent = p.why;
  }
  const flight = $("#flight");
  flight.innerHTML = "";
  for (let k = 1; k <= answer.figures.missions; k++) flight.add(new Option(String(k)));
}

// --- out: downloads and upload -------------------------------------------------------------

async function download(format) {
  clearErrors("download");
  const response = await postJSON(`/api/export/${format}`, request());
  if (!response.ok) {
    const [, message] = await errorOf(response);
    showError("download", message);
    return;
  }
  const named = /filename="([^"]+)"/.exec(response.headers.get("Content-Disposition") || "");
  const link = document.createElement("a");
  link.href = URL.createObjectURL(await response.blob());
  link.download = named ? named[1] : `mission.${format}`;
  document.body.appendChild(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 60000);
}

$("#upload").addEventListener("click", async () => {
  clearErrors("upload");
  const log = $("#upload-log");
  log.textContent = "";
  save();
  const body = { ...request(), connect: $("#connect").value.trim(), flight: Number($("#flight").value) };
  const response = await postJSON("/api/upload", body);
  if (!response.ok) {
    const [where, message] = await errorOf(response);
    showError(where === "upload" ? "upload" : where, message);
    return;
  }
  const reader = response.body.getReader();
  const decoder = new TextDecoder();
  let pending = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    pending += decoder.decode(value, { stream: true });
    const lines = pending.split("\n");
    pending = lines.pop();
    for (const line of lines.filter(Boolean)) {
      const item = JSON.parse(line);
      if (item.progress) log.textContent = `${log.textContent}${item.progress}\n`;
      if (item.done) log.textContent = `${log.textContent}${item.done}\n`;
      if (item.error) showError("upload", item.error);
      log.scrollTop = log.scrollHeight;
    }
  }
});

// --- start ---------------------------------------------------------------------------------

async function start() {
  const answer = await api("/api/config");
  if (!answer.ok) {
    const [where, message] = await errorOf(answer);
    showError(where, message);
    return;
  }
  const config = await answer.json();
  $("#version").textContent = config.version;
  if (config.tiles) {
    const osm = config.tiles.includes("openstreetmap.org");
    L.tileLayer(config.tiles, {
      maxZoom: 22, maxNativeZoom: 19, zIndex: 1,
      attribution: osm ? '&copy; <a href="https://www.openstreetmap.org/copyright">OpenStreetMap</a> contributors' : "",
    }).addTo(map);
  }
  const method = $('#settings [name="method"]');
  for (const name of config.methods) method.add(new Option(name));
  method.value = "spray";
  for (const format of config.formats) {
    const button = document.createElement("button");
    button.type = "button";
    button.dataset.format = format;
    button.textContent = `.${format}`;
    button.addEventListener("click", () => download(format));
    $("#downloads").appendChild(button);
  }
  const drawn = restore();
  showFootprintMode();
  setMode(null);
  render();
  if (drawn) fitToShapes();
  else map.setView([19.467468, -99.193345], 19);  // the paper's court, Mexico City
  showPlan(null);
  for (const input of $$("#settings [name]")) {
    input.addEventListener("change", () => { if (input.name === "footprint") showFootprintMode(); save(); schedulePlan(); });
  }
  $("#connect").addEventListener("change", save);
  schedulePlan();
  document.body.dataset.ready = "true";
}

start();
