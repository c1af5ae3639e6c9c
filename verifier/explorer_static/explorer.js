// verify explore's page: plain JS over the server's JSON (verifier/studies/explorer.py).
// The page holds a path of states (keys in the start's coordinates) and where it is on it;
// the URL's fragment holds the current state's canonical key and the model, so a state can
// be shared: #t=TABLE&s=SCHEDULER&a=AGREEMENT&k=KEY.
"use strict";

const OFFSETS = {N: [0, 2], NE: [1, 1], SE: [1, -1], S: [0, -2], SW: [-1, -1], NW: [-1, 1], stay: [0, 0]};
const HOP = 46;  // pixels per hop
const SVGNS = "http://www.w3.org/2000/svg";

const ui = {
  settings: null,
  ctx: {t: "0", s: "ssync", a: "one-axis"},
  path: [],        // [{key, label, flags, epoch}]: path[0] is the start
  pos: 0,          // the current state is path[pos]
  cur: null,       // the server's answer for it
  chosen: {},      // group -> robots chosen for the next step
  analysis: null,  // {key, answer} for the current state
  drawing: null,   // a Map "c,h" -> count while drawing a start
  trace: null,     // the trace opened, if any
  graph: null,     // {start, ctx, answer}: the state graph of the path's start, once opened
};

const $ = id => document.getElementById(id);

function showError(text) { $("error").textContent = text || ""; }

async function api(path, params, body) {
  const query = new URLSearchParams({t: ui.ctx.t, s: ui.ctx.s, a: ui.ctx.a, ...params});
  const response = await fetch(`api/${path}?${query}`, body === undefined ? {} : {method: "POST", body});
  const doc = await response.json();
  if (!response.ok) {
    showError(doc.error);
    throw new Error(doc.error);
  }
  showError("");
  return doc;
}

// ------------------------------------------------------------------ the URL

function writeUrl() {
  const params = new URLSearchParams({t: ui.ctx.t, s: ui.ctx.s, a: ui.ctx.a, k: ui.cur.canonical});
  history.replaceState(null, "", "#" + params.toString());
}

function readUrl() {
  const params = new URLSearchParams(location.hash.slice(1));
  if (!params.get("k")) return null;
  for (const name of ["t", "s", "a"]) if (params.get(name)) ui.ctx[name] = params.get(name);
  return params.get("k");
}

// ------------------------------------------------------------------ states and steps

// The start whose polygon P2 is judged against at path[pos]: none past a jump, whose state is
// in its own coordinates (where the path put the robots is not known).
function startFor(pos) {
  return ui.path.slice(1, pos + 1).some(entry => entry.jump) ? null : ui.path[0].key;
}

async function show(pos) {
  ui.pos = pos;
  ui.chosen = {};
  const entry = ui.path[pos];
  const params = {k: entry.key};
  if (pos > 0 && startFor(pos)) params.start = startFor(pos);
  ui.cur = await api("state", params);
  writeUrl();
  render();
}

async function startAt(key) {
  ui.path = [{key, label: "start", flags: [], epoch: null}];
  ui.trace = null;
  ui.analysis = null;
  await show(0);
}

async function step(act) {
  const params = {k: ui.cur.key, act};
  if (startFor(ui.pos)) params.start = startFor(ui.pos);
  const answer = await api("step", params);
  ui.path = ui.path.slice(0, ui.pos + 1);
  ui.path.push({key: answer.state.key, label: answer.label, flags: answer.flags, epoch: null});
  ui.analysis = null;
  await show(ui.path.length - 1);
}

// A click on a node of the state graph: its state follows the current one on the path, as a jump.
async function jump(key, node) {
  ui.path = ui.path.slice(0, ui.pos + 1);
  ui.path.push({key, label: `jump to ${node} of the state graph`, flags: [], epoch: null, jump: true});
  ui.analysis = null;
  await show(ui.path.length - 1);
}

function chosenAct() {
  if (ui.ctx.s === "async") {
    const groups = Object.keys(ui.chosen).filter(g => ui.chosen[g] > 0);
    if (groups.length !== 1) return null;
    const robot = ui.cur.robots[Number(groups[0])];
    return `${robot.pending ? "move" : "look"}:${groups[0]}`;
  }
  const parts = Object.entries(ui.chosen).filter(([, k]) => k > 0).map(([g, k]) => `${g}:${k}`);
  return parts.length ? parts.join(",") : null;
}

function choose(group) {
  const robot = ui.cur.robots[group];
  if (ui.ctx.s === "async") {
    // One robot per event: choosing another replaces the choice.
    ui.chosen = ui.chosen[group] ? {} : {[group]: 1};
  } else {
    ui.chosen[group] = ((ui.chosen[group] || 0) + 1) % (robot.count + 1);
  }
  render();
}

// ------------------------------------------------------------------ drawing

function xy(c, h) { return [c * Math.sqrt(3) / 2 * HOP, -h / 2 * HOP]; }

function el(name, attrs, parent) {
  const e = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function drawnRobots() {
  if (ui.drawing) return [...ui.drawing].map(([v, count]) => {
    const [c, h] = v.split(",").map(Number);
    return {c, h, count, group: null};
  });
  return ui.cur ? ui.cur.robots : [];
}

function startPolygon() {
  if (ui.drawing || ui.pos === 0 || !ui.path.length || !startFor(ui.pos)) return null;
  const cells = ui.path[0].key.split(";").map(g => g.match(/^(-?\d+),(-?\d+)/).slice(1, 3).map(Number));
  const cs = cells.map(([c]) => c), hs = cells.map(([, h]) => h);
  const [c0, c1, h0, h1] = [Math.min(...cs), Math.max(...cs), Math.min(...hs), Math.max(...hs)];
  return [[c0, h1], [c1, h1], [c1, h0], [(c0 + c1) / 2, h0 - (c1 - c0) / 2], [c0, h0]];
}

function drawGrid() {
  const svg = $("grid");
  svg.replaceChildren();
  const defs = el("defs", {}, svg);
  for (const [id, colour] of [["arrow", "#2c6fbb"], ["arrow-pending", "#8e44ad"]]) {
    const marker = el("marker", {id, viewBox: "0 0 10 10", refX: 8, refY: 5, markerWidth: 5, markerHeight: 5,
                                 orient: "auto-start-reverse"}, defs);
    el("path", {d: "M 0 0 L 10 5 L 0 10 z", fill: colour}, marker);
  }
  const robots = drawnRobots();
  const cells = robots.map(r => [r.c, r.h]);
  if (!cells.length) cells.push([0, 0]);
  const margin = 3;
  const cs = cells.map(([c]) => c), hs = cells.map(([, h]) => h);
  const cmin = Math.min(...cs) - margin, cmax = Math.max(...cs) + margin;
  const hmin = Math.min(...hs) - 2 * margin, hmax = Math.max(...hs) + 2 * margin;
  const [x0, y0] = xy(cmin, hmax), [x1, y1] = xy(cmax, hmin);
  svg.setAttribute("viewBox", `${x0 - HOP / 2} ${y0 - HOP / 2} ${x1 - x0 + HOP} ${y1 - y0 + HOP}`);
  const polygon = startPolygon();
  if (polygon) el("polygon", {class: "polygon", points: polygon.map(([c, h]) => xy(c, h).join(",")).join(" ")}, svg);
  for (let c = cmin; c <= cmax; c++) {
    for (let h = hmin; h <= hmax; h++) {
      if ((c + h) % 2 !== 0) continue;
      const [x, y] = xy(c, h);
      const dot = el("circle", {class: "vertex", cx: x, cy: y, r: 4, "data-vertex": `${c},${h}`}, svg);
      dot.addEventListener("click", () => vertexClicked(c, h, false));
      el("text", {class: "label", x: x + 5, y: y + 12}, svg).textContent = `${c},${h}`;
    }
  }
  for (const r of robots) {
    const [x, y] = xy(r.c, r.h);
    if (r.group !== null && r.move && r.move !== "stay" && !r.pending && !ui.cur.gathered) {
      const [dc, dh] = OFFSETS[r.move], [tx, ty] = xy(r.c + dc * 0.6, r.h + dh * 0.6);
      el("line", {class: "move", x1: x, y1: y, x2: tx, y2: ty}, svg);
    }
    if (r.pending) {
      const [dc, dh] = OFFSETS[r.pending], [tx, ty] = xy(r.c + dc * 0.7, r.h + dh * 0.7);
      el("line", {class: "pending", x1: x, y1: y, x2: tx, y2: ty}, svg);
    }
    const classes = ["robot"];
    if (r.group !== null && ui.chosen[r.group]) classes.push("chosen");
    if (r.group !== null && ui.cur.gathered) classes.push("gathered");
    const g = el("g", {class: classes.join(" "), "data-vertex": `${r.c},${r.h}`,
                       "data-group": r.group === null ? "" : r.group}, svg);
    el("circle", {cx: x, cy: y, r: 14}, g);
    const chosen = r.group !== null && ui.chosen[r.group] ? `${ui.chosen[r.group]}/` : "";
    el("text", {x, y: y + 4}, g).textContent = r.count > 1 || chosen ? `${chosen}${r.count}` : "";
    const title = el("title", {}, g);
    title.textContent = r.group === null ? `(${r.c},${r.h}) x${r.count}` :
      `group ${r.group}: (${r.c},${r.h}) x${r.count}, frame ${r.frame}, view ${r.view}, moves ${r.move}` +
      (r.pending ? `, recorded ${r.pending}` : "");
    g.addEventListener("click", event => {
      if (ui.drawing) vertexClicked(r.c, r.h, event.shiftKey);
      else choose(r.group);
    });
  }
}

function vertexClicked(c, h, more) {
  if (!ui.drawing) return;
  const v = `${c},${h}`, count = ui.drawing.get(v) || 0;
  if (count === 0 || more) ui.drawing.set(v, count + 1);
  else if (count === 1) ui.drawing.delete(v);
  else ui.drawing.set(v, count - 1);
  render();
}

function drawnKey() {
  return [...ui.drawing].map(([v, k]) => k > 1 ? `${v}*${k}` : v).join(";");
}

// ------------------------------------------------------------------ panels

function status(flags, id) {
  const mine = flags.filter(f => f.property === id);
  if (!mine.length) return null;
  const bad = mine.filter(f => f.violated);
  return bad.length ? {text: "violated: " + bad.map(f => f.kind).join(", "), css: "violated"} : {text: "holds", css: "holds"};
}

function cell(row, value) {
  const td = document.createElement("td");
  if (value) {
    td.textContent = value.text;
    td.className = value.css;
  } else td.textContent = "-";
  row.appendChild(td);
}

function renderProperties() {
  const body = $("properties").querySelector("tbody");
  body.replaceChildren();
  const here = ui.analysis && ui.analysis.key === ui.cur.key ? ui.analysis.answer : null;
  for (const p of ui.settings.properties) {
    const row = document.createElement("tr");
    row.dataset.property = p.id;
    const name = document.createElement("td");
    name.textContent = `${p.id} (${p.lemma})`;
    name.title = p.title;
    row.appendChild(name);
    const na = ui.cur.not_applicable[p.id];
    cell(row, na ? {text: "not applicable", css: "unknown"} : status(ui.cur.flags, p.id));
    cell(row, ui.pos > 0 ? status(ui.path[ui.pos].flags, p.id) : null);
    let from = null;
    if (here && here.complete) {
      const text = here.status[p.id];
      from = {text, css: text.startsWith("violated") ? "violated" : text === "holds" ? "holds" : "unknown"};
    }
    cell(row, from);
    body.appendChild(row);
  }
  $("witness").hidden = !(here && here.complete && here.worst.trace);
  $("analysis").textContent = here ? (here.complete ?
    `${here.states} states, ${here.transitions} transitions reachable; ${here.worst.note}` : here.note) : "";
}

function renderRobots() {
  const body = $("robots").querySelector("tbody");
  body.replaceChildren();
  for (const r of ui.cur.robots) {
    const row = document.createElement("tr");
    for (const value of [r.group, `(${r.c},${r.h})`, r.count, r.frame, r.pending || "", r.view, r.local_view,
                         `${r.local_move} (global ${r.move})`, ui.chosen[r.group] || 0]) {
      const td = document.createElement("td");
      td.textContent = value;
      row.appendChild(td);
    }
    row.addEventListener("click", () => choose(r.group));
    body.appendChild(row);
  }
}

function renderSuccessors() {
  const list = $("successors");
  list.replaceChildren();
  for (const s of ui.cur.successors) {
    const li = document.createElement("li");
    li.textContent = `${s.label}  \u2192  ${s.canonical}`;
    li.dataset.act = s.act;
    li.addEventListener("click", () => step(s.act));
    list.appendChild(li);
  }
  if (ui.cur.more_successors) {
    const li = document.createElement("li");
    li.textContent = "... more: choose the robots by clicking them";
    list.appendChild(li);
  }
  if (!ui.cur.successors.length) {
    const li = document.createElement("li");
    li.textContent = ui.cur.gathered ? "none: gathered" : !ui.cur.expanded ? "none: disconnected (P1)" : "none: a deadlock";
    list.appendChild(li);
  }
}

function renderPath() {
  const list = $("path");
  list.replaceChildren();
  ui.path.forEach((entry, i) => {
    const li = document.createElement("li");
    li.textContent = (entry.epoch ? `[epoch ${entry.epoch}] ` : "") + `${entry.label}: ${entry.key}`;
    li.classList.toggle("current", i === ui.pos);
    li.classList.toggle("jump", Boolean(entry.jump));
    li.addEventListener("click", () => show(i));
    list.appendChild(li);
  });
}

// ------------------------------------------------------------------ the state graph

async function openGraph() {
  $("graphinfo").textContent = "laying out...";
  const start = ui.path[0].key, ctx = {...ui.ctx};
  let answer;
  try {
    answer = await api("graph", {k: start});
  } catch (error) {
    $("graphinfo").textContent = "";
    return;
  }
  ui.graph = {start, ctx, answer};
  $("graphview").innerHTML = answer.svg;
  for (const node of $("graphview").querySelectorAll("g[data-key]")) {
    node.addEventListener("click", () => jump(node.dataset.key, node.dataset.node));
  }
  renderGraph();
  const current = $("graphview").querySelector("g.current");
  if (current) current.scrollIntoView({block: "nearest", inline: "nearest"});
}

function renderGraph() {
  const g = ui.graph;
  // A graph belongs to one start and one model: another start hides it until opened again.
  const mine = g && !ui.drawing && g.start === ui.path[0].key && ["t", "s", "a"].every(k => g.ctx[k] === ui.ctx[k]);
  $("graphview").hidden = !mine;
  $("graphhint").hidden = !mine;
  if (!mine) {
    if (!g) return;
    $("graphinfo").textContent = "";
    ui.graph = null;
    return;
  }
  let here = null;
  for (const node of $("graphview").querySelectorAll("g[data-key]")) {
    node.classList.toggle("current", node.dataset.key === ui.cur.canonical);
    if (node.dataset.key === ui.cur.canonical) here = node.dataset.node;
  }
  const a = g.answer;
  $("graphinfo").textContent = `${a.states} states, ${a.transitions} transitions, laid out by ` +
    `${a.layout === "dot" ? "Graphviz dot" : "BFS depth (no Graphviz)"}; ` +
    (here ? `the current state is ${here}.` : "the current state is not in this graph.");
}

function render() {
  document.body.classList.toggle("drawing", ui.drawing !== null);
  $("use").hidden = ui.drawing === null;
  $("draw").textContent = ui.drawing === null ? "Draw a start" : "Cancel drawing";
  drawGrid();
  if (ui.drawing) {
    $("hint").textContent = "Click vertices to place robots; shift-click a robot for one more there, click it for one fewer.";
    $("key").textContent = drawnKey();
    $("canonical").textContent = "";
    for (const id of ["back", "forward", "step", "fsync", "clear", "analyse", "graph"]) $(id).disabled = true;
    renderGraph();
    return;
  }
  for (const id of ["fsync", "clear", "analyse", "graph"]) $(id).disabled = false;
  $("key").textContent = ui.cur.key;
  $("canonical").textContent = ui.cur.canonical;
  const act = chosenAct();
  $("choice").textContent = act ? `chosen: ${act}` : "";
  $("step").disabled = !act || ui.ctx.s === "fsync";
  $("back").disabled = ui.pos === 0;
  $("forward").disabled = ui.pos >= ui.path.length - 1;
  $("hint").textContent = ui.ctx.s === "async"
    ? "ASYNC: click one robot, then Step: an idle robot Looks, one with a recorded move (purple) Moves."
    : "Click a robot to choose how many of its vertex's robots act (again for more), then Step; or FSYNC.";
  renderProperties();
  renderRobots();
  renderSuccessors();
  renderPath();
  renderGraph();
}

// ------------------------------------------------------------------ traces

function openTrace(trace, schedule = 0) {
  ui.trace = trace;
  ui.ctx = {t: String(trace.table), s: trace.scheduler, a: trace.agreement};
  syncSelects();
  ui.path = trace.schedules[schedule].states.map(s => ({...s}));
  ui.analysis = null;
  const loop = trace.loop_back_to === null || trace.loop_back_to === undefined ? ""
    : ` After the last step the configuration is that of step ${trace.loop_back_to} again: the cycle repeats.`;
  $("traceinfo").textContent = `${trace.property} (${trace.lemma}) ${trace.kind}: ${trace.description}; ` +
    `${trace.algorithm}, ${trace.scheduler}, ${trace.agreement}, n = ${trace.n}, ` +
    `${trace.schedules[schedule].states.length - 1} steps.${loop}`;
  const select = $("schedule");
  select.hidden = trace.schedules.length < 2;
  select.replaceChildren(...trace.schedules.map((s, i) => new Option(`schedule ${i + 1}: ${s.description}`, i)));
  select.value = String(schedule);
  return show(0);
}

async function loadSettings() {
  ui.settings = await (await fetch("api/settings")).json();
  ui.ctx.s = ui.settings.scheduler;
  ui.ctx.a = ui.settings.agreement;
  const fill = (id, values) => $(id).replaceChildren(...values.map(([v, text]) => new Option(text, v)));
  fill("table", ui.settings.tables.map(t => [String(t.id), t.name]));
  fill("scheduler", ui.settings.schedulers.map(s => [s, s]));
  fill("agreement", ui.settings.agreements.map(a => [a, a]));
  $("servertrace").hidden = !ui.settings.trace;
}

async function refreshTables() {
  const settings = await (await fetch("api/settings")).json();
  ui.settings.tables = settings.tables;
  $("table").replaceChildren(...settings.tables.map(t => new Option(t.name, String(t.id))));
}

function syncSelects() {
  $("table").value = ui.ctx.t;
  $("scheduler").value = ui.ctx.s;
  $("agreement").value = ui.ctx.a;
}

function wire() {
  $("draw").addEventListener("click", () => {
    ui.drawing = ui.drawing === null ? new Map() : null;
    render();
  });
  $("use").addEventListener("click", async () => {
    if (!ui.drawing.size) return showError("place at least one robot");
    const key = drawnKey();
    ui.drawing = null;
    await startAt(key).catch(() => render());
  });
  $("back").addEventListener("click", () => ui.pos > 0 && show(ui.pos - 1));
  $("forward").addEventListener("click", () => ui.pos < ui.path.length - 1 && show(ui.pos + 1));
  $("step").addEventListener("click", () => { const act = chosenAct(); if (act) step(act); });
  $("fsync").addEventListener("click", () => {
    if (ui.ctx.s === "async") return showError("ASYNC has no rounds: one robot Looks or Moves at a time");
    step("all");
  });
  $("clear").addEventListener("click", () => { ui.chosen = {}; render(); });
  $("analyse").addEventListener("click", async () => {
    $("analysis").textContent = "analysing...";
    const answer = await api("analysis", {k: ui.cur.key});
    ui.analysis = {key: ui.cur.key, answer};
    render();
  });
  $("witness").addEventListener("click", () => openTrace(ui.analysis.answer.worst.trace));
  $("graph").addEventListener("click", openGraph);
  for (const [id, name] of [["table", "t"], ["scheduler", "s"], ["agreement", "a"]]) {
    $(id).addEventListener("change", async () => {
      const previous = {...ui.ctx};
      ui.ctx[name] = $(id).value;
      // The path's states may not be states of the new model (frames, recorded moves): start
      // again from the current one, which the server checks.
      await startAt(ui.path[ui.pos].key).catch(() => { ui.ctx = previous; syncSelects(); });
    });
  }
  $("tracefile").addEventListener("change", async () => {
    const file = $("tracefile").files[0];
    if (!file) return;
    const trace = await api("trace", {}, await file.text());
    await refreshTables();
    await openTrace(trace);
  });
  $("servertrace").addEventListener("click", async () => openTrace(await api("trace", {})));
  $("schedule").addEventListener("change", () => openTrace(ui.trace, Number($("schedule").value)));
  window.addEventListener("hashchange", () => {
    const key = readUrl();
    if (key && (!ui.cur || key !== ui.cur.canonical)) { syncSelects(); startAt(key); }
  });
}

async function main() {
  wire();
  await loadSettings();
  const key = readUrl();
  syncSelects();
  if (key) return startAt(key);
  if (ui.settings.trace) return openTrace(await api("trace", {}));
  if (ui.settings.start) return startAt(ui.settings.start);
  ui.drawing = new Map();
  render();
}

main().catch(error => showError(String(error.message || error)));
