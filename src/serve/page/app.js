// The playground: the form, its presets and mutation mixes, the run
// streamed from the server as JSON lines, and the views drawn from them.
// Every number shown comes from the server (metro sample's code); the page
// only draws and formats.
"use strict";

const { num, count } = Plots;

const TARGETS = [
  { name: "f1 (slide 23)", target: "(x-0.5)^2", domain: "0,1" },
  { name: "two bumps", target: "exp(-(x-0.25)^2/0.0008)+exp(-(x-0.75)^2/0.0008)", domain: "0,1" },
  { name: "zero gap (slides 29–30)", target: "if(abs(x-0.5) < 0.1, 0, (x-0.5)^2)", domain: "0,1" },
  { name: "f·g (slide 33)", target: "exp(-0.5*((x-0.3)/0.01)^2)*(1+x)", domain: "0,1" },
];

const MIXES = [
  { name: "mutate1", specs: ["uniform"] },
  { name: "mutate2", specs: ["walk:0.1"] },
  { name: "10% / 90% (slide 27)", specs: ["uniform@0.1", "walk:0.1@0.9"] },
];

// The kinds of mutation a row can be, with their parameters.
const KINDS = {
  uniform: { label: "mutate1", title: "slide 24: x′ uniform on the domain", params: [] },
  mutate2: { label: "mutate2", title: "slide 25: x′ = x + 0.1(ξ − ½)", params: [] },
  walk: { label: "walk", title: "x′ = x + w(ξ − ½)", params: ["width w"] },
  gauss: { label: "gauss", title: "x′ = x + σz, z standard normal", params: ["σ"] },
  exp: { label: "exp", title: "slide 44: x′ = x ± r, r log-uniform in [rmin, rmax]", params: ["rmin", "rmax"] },
};
const DEFAULTS = { walk: ["0.1"], gauss: ["0.05"], exp: ["0.0001", "0.3"] };

const $ = (sel, root = document) => root.querySelector(sel);
const el = (tag, props = {}, ...children) => {
  const e = Object.assign(document.createElement(tag), props);
  for (const c of children) e.append(c);
  return e;
};

// ------------------------------------------------------------ the mix editor

// A mutation spec as a row: kind, parameters and weight.
function parseSpec(spec) {
  const [body, w] = spec.split("@");
  const parts = body.split(":");
  const weight = w === undefined ? "1" : w;
  if (parts[0] === "walk" && parts[1] === "0.1") return { kind: "mutate2", params: [], weight };
  if (parts[0] in KINDS) return { kind: parts[0], params: parts.slice(1), weight };
  return { kind: "walk", params: [body], weight };
}

function specOf(row) {
  const kind = $(".kind", row).value;
  const params = [...row.querySelectorAll(".param")].slice(0, KINDS[kind].params.length).map((p) => p.value.trim());
  const body = kind === "mutate2" ? "walk:0.1" : [kind, ...params].join(":");
  const w = $(".weight", row).value.trim();
  return w === "" || w === "1" ? body : `${body}@${w}`;
}

function addRow(side, spec) {
  const mix = $(".mix", side);
  if (!mix.children.length) {
    mix.append(el("div", { className: "mix-row mix-head" },
      el("span", { textContent: "mutation" }), el("span", { textContent: "parameter" }),
      el("span", { textContent: "" }), el("span", { textContent: "weight" }), el("span")));
  }
  const s = parseSpec(spec);
  const kind = el("select", { className: "kind", title: "mutation kind" });
  for (const [k, v] of Object.entries(KINDS)) kind.append(el("option", { value: k, textContent: v.label, title: v.title }));
  kind.value = s.kind;
  const params = [0, 1].map((i) => el("input", { className: "param", type: "text", value: s.params[i] || "" }));
  const weight = el("input", { className: "weight", type: "text", value: s.weight, title: "weight (normalised over the mix)" });
  const remove = el("button", { type: "button", textContent: "✕", title: "remove this mutation" });
  const row = el("div", { className: "mix-row" }, kind, params[0], params[1], weight, remove);
  const sync = () => {
    const names = KINDS[kind.value].params;
    params.forEach((p, i) => {
      p.disabled = i >= names.length;
      p.placeholder = names[i] || "";
      if (!p.disabled && p.value === "") p.value = (DEFAULTS[kind.value] || [])[i] || "";
      if (p.disabled) p.value = "";
    });
  };
  kind.addEventListener("change", () => { sync(); changed(); });
  remove.addEventListener("click", () => { row.remove(); changed(); });
  sync();
  mix.append(row);
}

function setMix(side, specs) {
  $(".mix", side).replaceChildren();
  for (const s of specs) addRow(side, s);
}

function mixOf(side) {
  return [...side.querySelectorAll(".mix-row:not(.mix-head)")].map(specOf);
}

// ------------------------------------------------------------ settings

const SIDES = { a: $("#side-a"), b: $("#side-b") };
const VIEWS = { a: $("#view-a"), b: $("#view-b") };
const COLORS = { a: Plots.PALETTE[0], b: Plots.PALETTE[1] };

function compareMode() {
  return document.body.classList.contains("compare");
}

function whole(id) {
  const v = $(id).value.trim();
  return /^\d+$/.test(v) ? Number(v) : v;
}

// The settings of one side, in metro sample's names.
function settingsOf(side) {
  return {
    target: $("#target").value,
    domain: $("#domain").value,
    mutations: mixOf(SIDES[side]),
    steps: whole("#steps"),
    chains: whole("#chains"),
    bins: whole("#bins"),
    seed: whole("#seed"),
    repeat: whole("#repeat"),
    recording: $(".expected", SIDES[side]).checked ? "expected-values" : "visited",
  };
}

// Whole numbers are checked here, so that the server's answer is about
// the run rather than about JSON.
function numbersProblem(s) {
  for (const k of ["steps", "chains", "bins", "seed", "repeat"]) {
    if (typeof s[k] !== "number") return `--${k} must be a whole number, got ${JSON.stringify(s[k])}`;
  }
  return null;
}

function pauseMs() {
  return $("#slow").checked ? 150 : 0;
}

// The view as a link: opening it fills the form and runs.
function permalink() {
  const q = new URLSearchParams();
  const a = settingsOf("a");
  q.set("target", a.target);
  q.set("domain", a.domain);
  for (const m of a.mutations) q.append("m", m);
  for (const k of ["steps", "chains", "seed", "bins", "repeat"]) q.set(k, String(a[k]));
  if (a.recording === "visited") q.set("ev", "0");
  if (compareMode()) {
    q.set("mode", "compare");
    for (const m of settingsOf("b").mutations) q.append("mb", m);
    if (!$(".expected", SIDES.b).checked) q.set("evb", "0");
  }
  if ($("#slow").checked) q.set("slow", "1");
  q.set("run", "1");
  return `/?${q}`;
}

function loadQuery() {
  const q = new URLSearchParams(location.search);
  if (q.has("target")) $("#target").value = q.get("target");
  if (q.has("domain")) $("#domain").value = q.get("domain");
  for (const k of ["steps", "chains", "seed", "bins", "repeat"]) if (q.has(k)) $(`#${k}`).value = q.get(k);
  if (q.getAll("m").length) setMix(SIDES.a, q.getAll("m"));
  if (q.getAll("mb").length) setMix(SIDES.b, q.getAll("mb"));
  $(".expected", SIDES.a).checked = q.get("ev") !== "0";
  $(".expected", SIDES.b).checked = q.get("evb") !== "0";
  $("#slow").checked = q.get("slow") === "1";
  setMode(q.get("mode") === "compare" ? "compare" : "run");
  return q.get("run") === "1";
}

// ------------------------------------------------------------ checking as one types

let checkTimer = null;
let checkSerial = 0;

function changed() {
  $("#permalink").href = permalink();
  clearTimeout(checkTimer);
  checkTimer = setTimeout(check, 250);
}

async function post(url, body, signal) {
  const res = await fetch(url, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
    signal,
  });
  if (!res.ok) {
    const j = await res.json().catch(() => ({ error: `${res.status} ${res.statusText}` }));
    throw new Error(j.error || res.statusText);
  }
  return res;
}

function showError(message) {
  const m = message || "";
  const onTarget = /^(A: |B: )?--(target|domain)/.test(m);
  $("#target-error").textContent = onTarget ? m : "";
  $("#error").textContent = onTarget ? "" : m;
  $("#target").classList.toggle("invalid", /--target/.test(m));
  $("#domain").classList.toggle("invalid", /--domain/.test(m));
}

async function check() {
  const serial = ++checkSerial;
  const sides = compareMode() ? ["a", "b"] : ["a"];
  const lines = [];
  let problem = null;
  for (const side of sides) {
    const s = settingsOf(side);
    const prefix = compareMode() ? `${side.toUpperCase()}: ` : "";
    const p = numbersProblem(s);
    if (p) { problem = problem || prefix + p; continue; }
    try {
      const res = await post("/api/check", { settings: s, pause_ms: pauseMs() });
      const j = await res.json();
      lines.push(compareMode() ? `# ${side.toUpperCase()}\n${j.command}` : j.command);
    } catch (e) {
      problem = problem || prefix + e.message;
    }
  }
  if (serial !== checkSerial) return;
  if (!running) showError(problem);
  if (!problem) $("#command").value = lines.join("\n");
}

// ------------------------------------------------------------ the run

let running = null;   // the AbortController of the run going on
let state = null;     // what the run has sent so far
let frame = null;

function freshSide() {
  return { start: null, progress: null, diagnostics: null, curves: [], finals: [], result: null };
}

async function run() {
  stop();
  const compare = compareMode();
  const sides = compare ? ["a", "b"] : ["a"];
  const settings = Object.fromEntries(sides.map((s) => [s, settingsOf(s)]));
  for (const s of sides) {
    const p = numbersProblem(settings[s]);
    if (p) { showError((compare ? `${s.toUpperCase()}: ` : "") + p); return; }
  }
  if (compare && settings.a.repeat < 2) {
    $("#repeat").value = "8";
    settings.a.repeat = settings.b.repeat = 8;
  }
  showError("");
  state = { compare, sides: { a: freshSide(), b: freshSide() }, verdict: null, error: null, began: performance.now() };
  clearViews();
  const ctrl = new AbortController();
  running = ctrl;
  $("#run").disabled = true;
  $("#stop").disabled = false;
  setStatus("running", "starting…");
  const link = permalink();
  history.replaceState(null, "", link);
  $("#permalink").href = link;
  try {
    const res = compare
      ? await post("/api/compare", { a: settings.a, b: settings.b, pause_ms: pauseMs() }, ctrl.signal)
      : await post("/api/run", { settings: settings.a, pause_ms: pauseMs() }, ctrl.signal);
    await readLines(res, onLine);
    if (state.error) setStatus("error", "failed");
    else if (isDone()) setStatus("done", `done in ${num((performance.now() - state.began) / 1000, 3)} s`);
    else setStatus("stopped", "stopped");
  } catch (e) {
    if (e.name === "AbortError") setStatus("stopped", "stopped");
    else { showError(e.message); setStatus("error", "refused"); }
  } finally {
    if (running === ctrl) running = null;
    $("#run").disabled = false;
    $("#stop").disabled = true;
    render();
  }
}

function isDone() {
  return state.compare ? state.verdict !== null : state.sides.a.result !== null;
}

function stop() {
  if (running) running.abort();
  running = null;
}

async function readLines(res, each) {
  const reader = res.body.getReader();
  const decoder = new TextDecoder();
  let buf = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += decoder.decode(value, { stream: true });
    let i;
    while ((i = buf.indexOf("\n")) >= 0) {
      const line = buf.slice(0, i);
      buf = buf.slice(i + 1);
      if (line.trim()) each(JSON.parse(line));
    }
  }
}

function onLine(m) {
  const side = state.sides[m.side || "a"];
  switch (m.type) {
    case "start":
      side.start = m;
      if (!state.compare) $("#command").value = m.command;
      else $("#command").value = ["a", "b"].filter((s) => state.sides[s].start)
        .map((s) => `# ${s.toUpperCase()}\n${state.sides[s].start.command}`).join("\n");
      break;
    case "progress":
      side.progress = m;
      if (m.diagnostics) side.diagnostics = m.diagnostics;
      if (side.firstAt === undefined) side.firstAt = performance.now() - state.began;
      (side.curves[m.repeat] = side.curves[m.repeat] || []).push([m.steps * side.start.settings.chains, m.l1_error]);
      setStatus("running", `${state.compare ? `repeat ${m.repeat + 1} of ${side.start.settings.repeat} · ` : ""}` +
        `${count(m.steps)} of ${count(side.start.settings.steps)} steps per chain`);
      break;
    case "repeat":
      side.finals[m.repeat] = m.l1_error;
      side.diagnostics = null;
      break;
    case "done":
      side.result = m.result;
      break;
    case "verdict":
      state.verdict = m.verdict;
      break;
    case "error":
      state.error = m.message;
      showError((state.compare ? `${(m.side || "a").toUpperCase()}: ` : "") + m.message);
      break;
  }
  // The end of a run is drawn at once; progress at the screen's pace.
  if (m.type === "done" || m.type === "verdict" || m.type === "error") render();
  else if (!frame) frame = requestAnimationFrame(() => { frame = null; render(); });
}

function setStatus(s, text) {
  const e = $("#status");
  e.dataset.state = s;
  e.textContent = text;
}

// ------------------------------------------------------------ the views

function clearViews() {
  for (const v of Object.values(VIEWS)) {
    $(".stats", v).replaceChildren();
    $(".flag", v).dataset.flag = "none";
  }
  $("#verdict").dataset.status = "none";
  $("#modes").replaceChildren();
}

function render() {
  if (!state) return;
  const sides = state.compare ? ["a", "b"] : ["a"];
  for (const s of sides) renderSide(s);
  renderL1(sides);
  if (state.compare) renderCompare();
  renderModes();
}

function stat(dl, key, label, value, exact) {
  const dd = el("dd", { textContent: value });
  dd.dataset.key = key;
  if (exact !== undefined && exact !== null) dd.dataset.value = String(exact);
  dl.append(el("div", {}, el("dt", { textContent: label }), dd));
}

const FLAG_TEXT = {
  rank_rhat: "rank R̂ > 1.01",
  bulk_ess: "bulk ESS < 100 per chain",
  tail_ess: "tail ESS < 100 per chain",
  rhat: "histogram R̂ > 1.05",
};

function renderSide(s) {
  const side = state.sides[s];
  const view = VIEWS[s];
  if (!side.start) return;
  const st = side.start;
  const r = side.result;
  const p = side.progress;
  const dl = $(".stats", view);
  dl.replaceChildren();
  const chains = st.settings.chains;
  if (r) {
    const rep = r.repeated;
    stat(dl, "mutations", "mutations", count(r.steps * r.chains));
    // With repeats, metro sample's single numbers are the first repeat's.
    const first = rep ? " (repeat 1)" : "";
    stat(dl, "l1", `L1 error${first}`, num(r.l1_error, 5), r.l1_error);
    if (rep) stat(dl, "l1_mean", `L1, mean of ${rep.repeats}`, `${num(rep.l1_error.value, 3)} [${num(rep.l1_error.lo, 3)}, ${num(rep.l1_error.hi, 3)}]`, rep.l1_error.value);
    stat(dl, "acceptance", `acceptance${first}`, num(r.acceptance_rate, 4), r.acceptance_rate);
    stat(dl, "rank_rhat", `rank R̂ of x${first}`, num(r.rank_rhat, 4), r.rank_rhat);
    stat(dl, "bulk_ess", "bulk ESS of x", count(r.bulk_ess), r.bulk_ess);
    stat(dl, "tail_ess", "tail ESS of x", count(r.tail_ess), r.tail_ess);
    stat(dl, "ess", "histogram ESS", count(r.ess), r.ess);
    stat(dl, "rhat", "histogram R̂", num(r.rhat, 4), r.rhat);
    stat(dl, "seconds", "run time", `${num(r.elapsed_s, 3)} s`);
    flag(view, r.flagged_by, r.rank_rhat, chains, null);
  } else if (p) {
    stat(dl, "mutations", "mutations", count(p.steps * chains));
    stat(dl, "l1", "L1 error", num(p.l1_error, 5), p.l1_error);
    stat(dl, "acceptance", "acceptance", num(p.acceptance_rate, 4), p.acceptance_rate);
    const d = side.diagnostics;
    stat(dl, "rank_rhat", "rank R̂ of x", d ? num(d.rank_rhat, 4) : "…");
    stat(dl, "bulk_ess", "bulk ESS of x", d ? count(d.bulk_ess) : "…");
    stat(dl, "tail_ess", "tail ESS of x", d ? count(d.tail_ess) : "…");
    if (side.firstAt !== undefined) stat(dl, "first", "first update", `${num(side.firstAt / 1000, 2)} s`);
    if (d) flag(view, d.flagged_by, d.rank_rhat, chains, d.steps * chains);
  }
  const density = r ? r.density : p ? p.density : null;
  const mut = r ? r.steps * r.chains : p ? p.steps * chains : 0;
  const which = r && r.repeated ? "repeat 1: " : p && st.settings.repeat > 1 ? `repeat ${p.repeat + 1}: ` : "";
  Plots.histogram($(".hist", view), {
    edges: st.edges, density, reference: st.reference_density,
    title: `${which}histogram after ${count(mut)} mutations${st.settings.recording === "visited" ? " (visited states)" : ""}`,
  });
  const acc = r ? r.acceptance_by_mutation : p ? p.acceptance_by_mutation : {};
  Plots.bars($(".accept", view), {
    groups: st.labels.map((l) => ({ label: l, values: [acc[l]] })),
    sides: [{ name: s.toUpperCase(), color: COLORS[s] }],
    title: "acceptance of each mutation",
  });
  if (p) {
    Plots.traces($(".traces", view), {
      chains: p.trace.chains, spacing: p.trace.spacing, lo: st.lo, hi: st.hi,
      cuts: st.modes.slice(1).map((m) => m[0]),
      title: `x of each chain${state.compare ? ` (repeat ${p.repeat + 1})` : ""}`,
    });
  }
}

// The stuck-chain flag: what flagged the run, or that nothing did; `at`
// is the mutations the live diagnostics were computed at (null: the end).
function flag(view, flagged, rankRhat, chains, at) {
  const f = $(".flag", view);
  const final = at === null;
  if (flagged && flagged.length) {
    f.dataset.flag = "stuck";
    f.textContent = `⚠ ${final ? "" : `at ${count(at)} mutations: `}flagged by ${flagged.map((k) => FLAG_TEXT[k] || k).join(", ")}: ` +
      `the chains have not mixed${final ? "" : " yet"}, so the histogram is not to be trusted.`;
  } else if (rankRhat === null || Number.isNaN(rankRhat)) {
    f.dataset.flag = "early";
    f.textContent = "too few states for R̂ and ESS yet";
  } else {
    f.dataset.flag = "ok";
    f.textContent = `${final ? "" : `at ${count(at)} mutations: `}not flagged: rank R̂ ≤ 1.01, bulk and tail ESS ≥ ${count(100 * chains)}` +
      `${final ? ", histogram R̂ ≤ 1.05" : ""}${chains < 2 ? " (one chain cannot see a mode it never visits)" : ""}`;
  }
}

function renderL1(sides) {
  const series = [];
  for (const s of sides) {
    const side = state.sides[s];
    side.curves.forEach((pts, k) => {
      const last = k === side.curves.length - 1;
      series.push({ name: last ? (state.compare ? `${s.toUpperCase()}` : "L1 error") : null, color: COLORS[s], points: pts, faint: !last });
    });
  }
  // Current repeats drawn last, on top.
  series.sort((x, y) => Number(!x.faint) - Number(!y.faint));
  Plots.logLog($("#l1plot"), {
    series, title: "L1 error of the histogram against mutations",
    xlabel: "mutations (all chains)", ylabel: "L1 error Σ|p̂ − p|",
  });
}

function renderCompare() {
  const v = state.verdict;
  const box = $("#verdict");
  if (v) {
    box.dataset.status = v.status;
    box.textContent = v.text;
    box.dataset.lower = v.lower || "";
  } else if (state.sides.a.start) {
    box.dataset.status = "running";
    box.textContent = `running repeat ${Math.max(1, state.sides.a.finals.length + 1)} of ${state.sides.a.start.settings.repeat} on both sides…`;
  }
  Plots.repeats($("#repeatplot"), {
    title: "final L1 error of every repeat",
    sides: ["a", "b"].map((s) => ({
      name: s.toUpperCase(), color: COLORS[s], values: state.sides[s].finals.filter((x) => x !== undefined),
      estimate: v ? v[`l1_${s}`] : null,
    })),
  });
}

// Mode masses and crossings, when the target has separate modes.
function renderModes() {
  const t = $("#modes");
  t.replaceChildren();
  const sides = (state.compare ? ["a", "b"] : ["a"]).filter((s) => state.sides[s].result);
  const r0 = sides.length && state.sides[sides[0]].result;
  if (!r0 || r0.modes.length < 2) return;
  const head = el("tr", {}, el("th", { textContent: "mode" }), el("th", { textContent: "exact mass" }));
  for (const s of sides) {
    const n = state.compare ? ` ${s.toUpperCase()}` : "";
    head.append(el("th", { textContent: `chains' mass${n}` }), el("th", { textContent: `crossings per chain${n}` }));
  }
  t.append(head);
  r0.modes.forEach((m, k) => {
    const row = el("tr", {}, el("td", { textContent: `[${num(m.lo, 3)}, ${num(m.hi, 3)}]` }), el("td", { textContent: num(m.exact_mass, 4) }));
    for (const s of sides) {
      const mm = state.sides[s].result.modes[k];
      row.append(el("td", { textContent: num(mm.mass, 4) }), el("td", { textContent: num(mm.crossings_per_chain, 4) }));
    }
    t.append(row);
  });
}

// ------------------------------------------------------------ wiring

function setMode(mode) {
  document.body.classList.toggle("compare", mode === "compare");
  $("#mode-run").classList.toggle("active", mode !== "compare");
  $("#mode-compare").classList.toggle("active", mode === "compare");
  if (mode === "compare" && Number($("#repeat").value) < 2) $("#repeat").value = "8";
  if (mode !== "compare" && state && state.compare) { state = null; clearViews(); }
  changed();
}

function init() {
  const presets = $("#target-presets");
  for (const p of TARGETS) {
    const b = el("button", { type: "button", textContent: p.name, title: p.target });
    b.addEventListener("click", () => { $("#target").value = p.target; $("#domain").value = p.domain; changed(); });
    presets.append(b);
  }
  for (const side of Object.values(SIDES)) {
    for (const m of MIXES) {
      const b = el("button", { type: "button", textContent: m.name, title: m.specs.join(" ") });
      b.addEventListener("click", () => { setMix(side, m.specs); changed(); });
      $(".mix-presets", side).append(b);
    }
    $(".add", side).addEventListener("click", () => { addRow(side, "walk:0.1"); changed(); });
  }
  setMix(SIDES.a, MIXES[2].specs);
  setMix(SIDES.b, MIXES[1].specs);
  $("#form").addEventListener("input", changed);
  $("#form").addEventListener("change", changed);
  $("#form").addEventListener("submit", (e) => { e.preventDefault(); run(); });
  $("#stop").addEventListener("click", stop);
  $("#copy").addEventListener("click", () => navigator.clipboard && navigator.clipboard.writeText($("#command").value));
  $("#mode-run").addEventListener("click", () => setMode("run"));
  $("#mode-compare").addEventListener("click", () => setMode("compare"));
  window.addEventListener("resize", () => render());
  const auto = loadQuery();
  changed();
  if (auto) run();
}

init();
