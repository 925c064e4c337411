// wingman topology edit: the page. Every change is sent to the server, which edits the DOT text,
// checks it with the code of `wingman topology check` and answers the new state; the page only
// draws that state (web/include/wingman/web/editor_server.h lists the API).
"use strict";

const $ = (id) => document.getElementById(id);
let S = null;            // the server's state
let selected = null;     // {uav: id} or {edge: [from, to]}
let picking = null;      // {what: "connect"|"leader"|"follower", label}: the next UAV click completes it
const nodeGroups = {}, edgeGroups = {};
// For tests: the state, a counter of drawings, the last message, and where to click an edge.
const E = (window.editor = { state: null, drawn: 0, message: "", busy: false, edgePoint: null });
let vizReady = Viz.instance();

function say(text, kind) {
  const m = $("message");
  m.textContent = text;
  m.className = kind || "";
  E.message = text;
}

async function call(path, body) {
  E.busy = true;
  try {
    const r = await fetch(path, {
      method: body === undefined ? "GET" : "POST",
      headers: body === undefined ? {} : { "Content-Type": "application/json" },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = await r.text();
    if (!r.ok) {
      say(text.trim() + ` (HTTP ${r.status})`, "error");
      return null;
    }
    const s = JSON.parse(text);
    say("");
    await show(s);
    return s;
  } catch (e) {
    say("the editor's server does not answer: " + e, "error");
    return null;
  } finally {
    E.busy = false;
  }
}

const edit = (op) => call("/api/edit", op);
const key = (from, to) => from + "->" + to;

async function show(s) {
  S = E.state = s;
  $("file").textContent = s.file + (s.scenario ? " (the topology of " + s.scenario + ")" : "");
  $("dirty").hidden = !s.dirty;
  const v = $("verdict");
  v.textContent = s.problems.length ? s.problems.length + " problem" + (s.problems.length > 1 ? "s" : "") : "valid";
  v.className = "pill " + (s.problems.length ? "invalid" : "valid");
  $("undo").disabled = !s.can_undo;
  $("redo").disabled = !s.can_redo;
  $("force").hidden = !s.problems.length;
  $("text").textContent = s.text;
  $("scenario-box").hidden = !s.scenario;
  $("scenario-text").textContent = s.scenario_text || "";
  if (selected && selected.uav && !s.nodes.some((n) => n.id === selected.uav)) selected = null;
  if (selected && selected.edge && !s.edges.some((e) => e.from === selected.edge[0] && e.to === selected.edge[1])) selected = null;
  picking = null;
  await draw();
  listProblems();
  showSelection();
}

function listProblems() {
  const ol = $("problems");
  ol.textContent = "";
  if (!S.problems.length) {
    const li = document.createElement("li");
    li.className = "none";
    li.textContent = "none: wingman topology check accepts this formation";
    ol.appendChild(li);
  }
  S.problems.forEach((p) => {
    const li = document.createElement("li");
    li.textContent = (p.line ? "line " + p.line + ": " : "") + p.message;
    li.onclick = () => {
      if (p.edges.length) selected = { edge: p.edges[0] };
      else if (p.uavs.length) selected = { uav: p.uavs[0] };
      mark();
      showSelection();
    };
    ol.appendChild(li);
  });
}

async function draw() {
  const viz = await vizReady;
  const box = $("graph");
  const svg = viz.renderSVGElement(S.dot);
  box.textContent = "";
  box.appendChild(svg);
  for (const k in nodeGroups) delete nodeGroups[k];
  for (const k in edgeGroups) delete edgeGroups[k];
  for (const g of svg.querySelectorAll("g.node")) {
    const id = g.querySelector("title").textContent;
    g.dataset.uav = id;
    nodeGroups[id] = g;
    g.addEventListener("click", (ev) => { ev.stopPropagation(); clickUav(id); });
  }
  for (const g of svg.querySelectorAll("g.edge")) {
    const t = g.querySelector("title").textContent;  // "a->b"
    g.dataset.edge = t;
    edgeGroups[t] = g;
    const path = g.querySelector("path");
    if (path) {  // a wide invisible stroke to click on
      const hit = path.cloneNode();
      hit.setAttribute("class", "hit");
      g.appendChild(hit);
    }
    const [from, to] = t.split("->");
    g.addEventListener("click", (ev) => { ev.stopPropagation(); clickEdge(from, to); });
  }
  svg.addEventListener("click", () => { if (!picking) { selected = null; mark(); showSelection(); } });
  // Problem numbers on what they name, and the checker's message as the tooltip.
  const NS = "http://www.w3.org/2000/svg";
  S.problems.forEach((p, k) => {
    const targets = p.uavs.map((u) => nodeGroups[u]).concat(p.edges.map(([a, b]) => edgeGroups[key(a, b)]));
    for (const g of targets) {
      if (!g) continue;
      g.classList.add("problem");
      const title = g.querySelector("title");
      title.textContent += "\n" + (k + 1) + ". " + p.message;
      let x, y;
      if (g.classList.contains("node")) {
        const b = g.getBBox();
        x = b.x + b.width - 2; y = b.y + 2;
      } else {
        const path = g.querySelector("path");
        const pt = path.getPointAtLength(path.getTotalLength() / 2);
        x = pt.x + 9; y = pt.y;
      }
      const n = g.querySelectorAll("circle.badge").length;
      const c = document.createElementNS(NS, "circle");
      c.setAttribute("class", "badge");
      c.setAttribute("cx", x + 16 * n); c.setAttribute("cy", y); c.setAttribute("r", 8);
      const t = document.createElementNS(NS, "text");
      t.setAttribute("class", "badge");
      t.setAttribute("x", x + 16 * n); t.setAttribute("y", y + 4); t.setAttribute("text-anchor", "middle");
      t.textContent = String(k + 1);
      g.appendChild(c);
      g.appendChild(t);
    }
  });
  mark();
  E.drawn += 1;
}

// Where a click lands on the middle of edge "a->b" (page coordinates), for tests.
E.edgePoint = (t) => {
  const g = edgeGroups[t];
  if (!g) return null;
  const path = g.querySelector("path");
  const p = path.getPointAtLength(path.getTotalLength() / 2);
  const m = path.getScreenCTM();
  return { x: m.a * p.x + m.c * p.y + m.e, y: m.b * p.x + m.d * p.y + m.f };
};

function mark() {
  for (const g of Object.values(nodeGroups)) g.classList.remove("selected");
  for (const g of Object.values(edgeGroups)) g.classList.remove("selected");
  $("graph").classList.toggle("picking", !!picking);
  if (!selected) return;
  const g = selected.uav ? nodeGroups[selected.uav] : edgeGroups[key(...selected.edge)];
  if (g) g.classList.add("selected");
}

function clickUav(id) {
  if (picking && selected) {
    const p = picking;
    picking = null;
    if (p.what === "connect") return edit({ op: "add_edge", from: selected.uav, to: id, role: p.role || "" });
    const [from, to] = selected.edge;
    if (p.what === "leader") return edit({ op: "retarget_edge", from, to, new_from: id, new_to: to });
    if (p.what === "follower") return edit({ op: "retarget_edge", from, to, new_from: from, new_to: id });
  }
  selected = { uav: id };
  mark();
  showSelection();
}

function clickEdge(from, to) {
  picking = null;
  selected = { edge: [from, to] };
  mark();
  showSelection();
}

function button(label, id, onclick) {
  const b = document.createElement("button");
  b.textContent = label;
  b.id = id;
  b.onclick = onclick;
  return b;
}

function row(...children) {
  const d = document.createElement("div");
  d.className = "row";
  for (const c of children) d.append(c);
  return d;
}

function pick(what, role, label) {
  picking = { what, role };
  mark();
  say(label + " (Esc: cancel)");
}

function problemsOf(match) {
  return S.problems.map((p, k) => [p, k]).filter(([p]) => match(p));
}

function showSelection() {
  const box = $("selection");
  box.textContent = "";
  const h = document.createElement("h2");
  h.textContent = "Selection";
  box.appendChild(h);
  if (!selected) {
    const p = document.createElement("p");
    p.className = "hint";
    p.textContent = "Click a UAV or an edge in the drawing.";
    box.appendChild(p);
    return;
  }
  let mine;
  if (selected.uav) {
    const id = selected.uav;
    const b = document.createElement("b");
    b.textContent = "UAV " + id + (S.lead === id ? " (the lead)" : "");
    box.appendChild(b);
    const input = document.createElement("input");
    input.id = "rename-to";
    input.value = id;
    input.size = 12;
    input.spellcheck = false;
    box.appendChild(row(input, button("Rename", "rename", () => edit({ op: "rename_uav", id, to: input.value.trim() }))));
    box.appendChild(row(
      button("Add follower…", "connect", () => pick("connect", "", "click the UAV that is to follow " + id)),
      button("Add backup follower…", "connect-backup", () => pick("connect", "backup", "click the UAV that is to have " + id + " as a backup")),
      button("Remove UAV", "remove-uav", () => edit({ op: "remove_uav", id }))));
    mine = problemsOf((p) => p.uavs.includes(id));
  } else {
    const [from, to] = selected.edge;
    const e = S.edges.find((x) => x.from === from && x.to === to);
    const b = document.createElement("b");
    b.textContent = "edge " + from + " → " + to + ": " + (e.nominal ? "nominal" : "backup") +
                    (e.role ? " (role=" + e.role + ")" : " (unmarked)");
    box.appendChild(b);
    box.appendChild(row(
      button("Mark nominal", "mark-nominal", () => edit({ op: "set_role", from, to, role: "nominal" })),
      button("Mark backup", "mark-backup", () => edit({ op: "set_role", from, to, role: "backup" })),
      button("Unmark", "mark-none", () => edit({ op: "set_role", from, to, role: "" }))));
    box.appendChild(row(
      button("Change leader…", "retarget-from", () => pick("leader", "", "click the new leader of " + to)),
      button("Change follower…", "retarget-to", () => pick("follower", "", "click the UAV that is to follow " + from + " instead")),
      button("Remove edge", "remove-edge", () => edit({ op: "remove_edge", from, to }))));
    mine = problemsOf((p) => p.edges.some(([a, c]) => a === from && c === to));
  }
  for (const [p, k] of mine) {
    const d = document.createElement("div");
    d.className = "problem";
    d.textContent = (k + 1) + ". " + p.message;
    box.appendChild(d);
  }
}

async function save(force) {
  const s = await call("/api/save", { force });
  if (s) say("saved " + s.file + " (" + s.saved + " bytes)", "ok");
}

$("undo").onclick = () => call("/api/undo", {});
$("redo").onclick = () => call("/api/redo", {});
$("save").onclick = () => save(false);
$("force").onclick = () => save(true);
$("reload").onclick = () => call("/api/reload", {});
$("add-uav").onclick = async () => {
  const id = $("new-id").value.trim();
  const leader = selected && selected.uav;
  if (!(await edit({ op: "add_uav", id }))) return;
  $("new-id").value = "";
  if (leader) await edit({ op: "add_edge", from: leader, to: id });
};
$("new").onclick = () => call("/api/new", { shape: $("shape").value, n: Number($("shape-n").value) });
document.addEventListener("keydown", (ev) => {
  if (ev.key === "Escape" && picking) {
    picking = null;
    mark();
    say("");
  }
  if (!(ev.ctrlKey || ev.metaKey) || ev.target.tagName === "INPUT") return;
  if (ev.key === "z") { ev.preventDefault(); call("/api/undo", {}); }
  if (ev.key === "y") { ev.preventDefault(); call("/api/redo", {}); }
  if (ev.key === "s") { ev.preventDefault(); save(false); }
});

call("/api/state").then(() => { E.ready = true; });
