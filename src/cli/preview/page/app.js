// texl preview page: shows the frames the server pushes (server-sent
// events), the diagnostics over the last good image, and controls built
// from the script's parameters (GET /api/params). No build step, no
// dependencies: it is embedded in the texl binary.
"use strict";

const $ = (id) => document.getElementById(id);
const frame = $("frame");
const diagnostics = $("diagnostics");
const status = $("status");

let controls = null;      // what the server renders (GET/POST /api/controls)
let document_ = null;     // the parameter document
let sending = false;      // a POST /api/controls is in flight
let dirty = false;        // the controls changed while it was
let fullSize = [512, 384];
let frameCount = 0;

// Exposed for the browser test and for curious users.
window.texlPreview = { frames: () => frameCount, controls: () => controls };

function showDiagnostics(text, kind) {
  if (text) {
    diagnostics.textContent = text;
    diagnostics.className = kind;
    diagnostics.hidden = false;
  } else {
    diagnostics.textContent = "";
    diagnostics.hidden = true;
  }
}

function onFrame(event) {
  const data = JSON.parse(event.data);
  frame.src = "data:image/png;base64," + data.png;
  frame.dataset.generation = data.generation;
  frame.dataset.pass = data.pass;
  frame.dataset.refined = data.refined;
  fullSize = [data.full_width, data.full_height];
  frame.style.aspectRatio = data.full_width + " / " + data.full_height;
  frameCount += 1;
  frame.dataset.frames = frameCount;
  showDiagnostics(data.problems, "runtime");
  status.textContent = (data.refined ? "refined" : "first pass") + " · " + data.width + "×" +
    data.height + " · " + data.spp + " spp · " + data.millis + " ms";
}

function onDiagnostics(event) {
  const data = JSON.parse(event.data);
  showDiagnostics(data.text, data.kind === "runtime" ? "runtime" : "compile");
  status.textContent = "error — the last good image stays until it is fixed";
}

function connect() {
  const events = new EventSource("/events");
  events.addEventListener("frame", onFrame);
  events.addEventListener("diagnostics", onDiagnostics);
  events.addEventListener("params", (event) => applyDocument(JSON.parse(event.data)));
  events.onopen = () => { if (!frameCount) status.textContent = "rendering…"; };
  events.onerror = () => { status.textContent = "disconnected — is texl preview still running?"; };
}

// --- controls ---------------------------------------------------------

function postControls() {
  if (sending) { dirty = true; return; }
  sending = true;
  fetch("/api/controls", {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(controls),
  }).then((response) => response.ok ? null : response.json().then((body) => {
    status.textContent = "control refused: " + body.error;
  })).catch(() => {}).finally(() => {
    sending = false;
    if (dirty) { dirty = false; postControls(); }
  });
}

function currentTexture() {
  if (!document_ || !document_.textures.length) return null;
  const named = document_.textures.find((t) => t.name === controls.texture);
  return named || document_.textures[document_.textures.length - 1];
}

// A slider's range: the declared one, or one around the default.
function sliderRange(parameter) {
  if (parameter.range) return parameter.range;
  const d = Number(parameter.default);
  if (d > 0) return [0, Math.max(4 * d, 1)];
  if (d < 0) return [Math.min(4 * d, -1), 0];
  return [-1, 1];
}

function hex(value) {
  const byte = (v) => Math.round(Math.min(Math.max(v, 0), 1) * 255).toString(16).padStart(2, "0");
  return "#" + value.slice(0, 3).map(byte).join("");
}

function fromHex(text) {
  return [1, 3, 5].map((i) => Math.round(parseInt(text.slice(i, i + 2), 16) / 255 * 1000) / 1000);
}

function setParameter(name, value) {
  controls.parameters[name] = value;
  postControls();
}

function parameterControl(parameter) {
  const row = document.createElement("div");
  row.className = "parameter";
  row.dataset.name = parameter.name;
  const label = document.createElement("div");
  const value = parameter.name in controls.parameters
    ? controls.parameters[parameter.name] : parameter.default;
  label.innerHTML = '<span class="name"></span> <span class="type"></span> <output></output>';
  label.querySelector(".name").textContent = parameter.name;
  label.querySelector(".type").textContent = parameter.type;
  const shown = label.querySelector("output");
  row.appendChild(label);
  switch (parameter.type) {
    case "float":
    case "int": {
      const [lo, hi] = sliderRange(parameter);
      const input = document.createElement("input");
      input.type = "range";
      input.min = lo;
      input.max = hi;
      input.step = parameter.type === "int" ? 1 : (hi - lo) / 1000;
      input.value = value;
      input.setAttribute("aria-label", parameter.name);
      shown.textContent = Number(value).toFixed(parameter.type === "int" ? 0 : 3);
      input.addEventListener("input", () => {
        const v = parameter.type === "int" ? Math.round(Number(input.value)) : Number(input.value);
        shown.textContent = v.toFixed(parameter.type === "int" ? 0 : 3);
        setParameter(parameter.name, v);
      });
      row.appendChild(input);
      break;
    }
    case "mode": {
      // A mode parameter: one of its named choices.
      const select = document.createElement("select");
      for (const choice of parameter.choices || []) {
        const option = document.createElement("option");
        option.value = choice;
        option.textContent = choice;
        option.selected = choice === value;
        select.appendChild(option);
      }
      select.setAttribute("aria-label", parameter.name);
      select.addEventListener("change", () => setParameter(parameter.name, select.value));
      row.appendChild(select);
      break;
    }
    case "bool": {
      const input = document.createElement("input");
      input.type = "checkbox";
      input.checked = Boolean(value);
      input.setAttribute("aria-label", parameter.name);
      input.addEventListener("change", () => setParameter(parameter.name, input.checked));
      row.appendChild(input);
      break;
    }
    case "color": {
      // The picker's components are used as they are (0–1 per channel).
      const input = document.createElement("input");
      input.type = "color";
      input.value = hex(value);
      input.setAttribute("aria-label", parameter.name);
      input.addEventListener("input", () => setParameter(parameter.name, fromHex(input.value)));
      row.appendChild(input);
      break;
    }
    default: {
      // vec2, vec3: one number field per component.
      const box = document.createElement("div");
      box.className = "vector";
      const components = Array.isArray(value) ? value.slice() : [value];
      components.forEach((component, index) => {
        const input = document.createElement("input");
        input.type = "number";
        input.step = 0.05;
        input.value = component;
        input.setAttribute("aria-label", parameter.name + "[" + index + "]");
        input.addEventListener("input", () => {
          const v = Number(input.value);
          if (!Number.isFinite(v)) return;
          components[index] = v;
          setParameter(parameter.name, components.slice());
        });
        box.appendChild(input);
      });
      row.appendChild(box);
    }
  }
  return row;
}

function buildParameterControls() {
  const box = $("parameters");
  box.innerHTML = "";
  const texture = currentTexture();
  if (!texture) return;
  $("title").textContent = document_.file + " · " + texture.name;
  if (!texture.parameters.length) box.innerHTML = '<p class="hint">none</p>';
  for (const parameter of texture.parameters) box.appendChild(parameterControl(parameter));
  $("time-controls").hidden = !texture.globals.includes("time");
}

// A new parameter document (after a save): keep the values of parameters
// that still exist with the same type.
function applyDocument(next) {
  const before = currentTexture();
  document_ = next;
  const names = next.textures.map((t) => t.name);
  const picker = $("texture");
  picker.innerHTML = "";
  for (const name of names) {
    const option = document.createElement("option");
    option.textContent = name;
    picker.appendChild(option);
  }
  $("texture-row").hidden = names.length < 2;
  if (controls.texture && !names.includes(controls.texture)) controls.texture = null;
  picker.value = currentTexture().name;
  const after = currentTexture();
  const kept = {};
  for (const parameter of after.parameters) {
    const old = before && before.parameters.find((p) => p.name === parameter.name);
    if (old && old.type === parameter.type && parameter.name in controls.parameters) {
      kept[parameter.name] = controls.parameters[parameter.name];
    }
  }
  const changed = JSON.stringify(kept) !== JSON.stringify(controls.parameters);
  controls.parameters = kept;
  buildParameterControls();
  if (changed) postControls();
}

function wireSceneControls() {
  for (const id of ["object", "view", "quality"]) {
    const select = $(id);
    select.value = controls[id];
    select.addEventListener("change", () => { controls[id] = select.value; postControls(); });
  }
  $("texture").addEventListener("change", () => {
    controls.texture = $("texture").value;
    controls.parameters = {};
    buildParameterControls();
    postControls();
  });
  $("reset").addEventListener("click", () => {
    controls.parameters = {};
    buildParameterControls();
    postControls();
  });
}

// --- time -------------------------------------------------------------

let timer = null;

function setTime(t) {
  controls.time = Math.round(t * 1000) / 1000;
  $("time").value = controls.time;
  $("time-value").textContent = controls.time.toFixed(2);
  postControls();
}

function wireTimeControls() {
  $("time").addEventListener("input", () => setTime(Number($("time").value)));
  $("play").addEventListener("click", () => {
    if (timer) {
      clearInterval(timer);
      timer = null;
      $("play").textContent = "play";
      return;
    }
    const fps = Math.min(Math.max(Number($("fps").value) || 12, 1), 60);
    $("play").textContent = "pause";
    timer = setInterval(() => {
      const max = Number($("time").max);
      let t = controls.time + 1 / fps;
      if (t > max) t = 0;
      setTime(t);
    }, 1000 / fps);
  });
}

// --- save and probe ----------------------------------------------------

function wireSave() {
  $("save").addEventListener("click", () => {
    const name = $("save-name").value.trim();
    fetch("/api/save", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(name ? { name } : {}),
    }).then((response) => response.json()).then((body) => {
      $("save-result").textContent = body.error ? "error: " + body.error :
        "wrote " + body.png + "\n  and " + body.exr + (body.refined ? "" : " (first pass)") +
        "\n\nthe same from the command line:\n" + body.command +
        (body.caveat ? "\n(" + body.caveat + ")" : "");
    });
  });
}

// Numbers to five significant digits, vectors as (x, y, z).
function probeCell(cell) {
  if (typeof cell === "string") return cell;
  if (typeof cell === "number") return String(Number(cell.toPrecision(5)));
  if (Array.isArray(cell) && cell.every((c) => typeof c === "number")) {
    return "(" + cell.map(probeCell).join(", ") + ")";
  }
  return JSON.stringify(cell);
}

function probeTable(value) {
  const table = document.createElement("table");
  const addRow = (cells, header) => {
    const row = table.insertRow();
    for (const cell of cells) {
      const element = document.createElement(header ? "th" : "td");
      element.textContent = probeCell(cell);
      row.appendChild(element);
    }
  };
  for (const [key, entry] of Object.entries(value)) {
    if (Array.isArray(entry) && entry.length && typeof entry[0] === "object" && entry[0] !== null) {
      addRow([key], true);
      const columns = Object.keys(entry[0]);
      addRow(columns, true);
      for (const item of entry) addRow(columns.map((c) => item[c]), false);
    } else {
      addRow([key, entry], false);
    }
  }
  return table;
}

function wireProbe() {
  frame.addEventListener("click", (event) => {
    const rect = frame.getBoundingClientRect();
    const x = Math.min(fullSize[0] - 1, Math.floor((event.clientX - rect.left) / rect.width * fullSize[0]));
    const y = Math.min(fullSize[1] - 1, Math.floor((event.clientY - rect.top) / rect.height * fullSize[1]));
    const box = $("probe");
    box.textContent = "probing " + x + ", " + y + "…";
    fetch("/api/probe?x=" + x + "&y=" + y).then((response) => response.json()).then((body) => {
      box.innerHTML = "";
      if (body.error) {
        const message = document.createElement("p");
        message.className = "error";
        message.textContent = body.error;
        box.appendChild(message);
      } else {
        // One camera sample's view (the first that hit), with the count.
        const hits = body.samples.filter((sample) => sample.hit);
        const summary = document.createElement("p");
        summary.textContent = "pixel " + body.pixel.join(", ") + ": " + body.samples.length +
          " camera sample(s), " + hits.length + " on an object" + (hits.length ? "; the first:" : "");
        box.appendChild(summary);
        if (hits.length) box.appendChild(probeTable(hits[0].hit));
      }
    });
  });
}

// --- start ---------------------------------------------------------------

fetch("/api/controls").then((response) => response.json()).then((initial) => {
  controls = initial;
  wireSceneControls();
  wireTimeControls();
  wireSave();
  wireProbe();
  connect();
  return fetch("/api/params");
}).then((response) => response.ok ? response.json() : null).then((next) => {
  if (next) applyDocument(next);
});
