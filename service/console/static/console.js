// The operator console: every byte it shows comes from the public REST API with the pasted key.
// The key lives in sessionStorage and travels only in the Authorization header.

import { matches } from "./predicate.js";

const KEY = "physmem.key";
const SPACE = "physmem.space";
const $ = (id) => document.getElementById(id);

const state = {
  role: null,
  space: null,
  view: "principles",
  principles: { cursors: [null], items: [] },
  hypothesesCursor: null,
  episodesCursor: null,
  config: null,
  keyNames: new Map(),
};

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attrs)) {
    if (value === null || value === undefined || value === false) continue;
    if (name.startsWith("on")) node.addEventListener(name.slice(2), value);
    else if (name === "text") node.textContent = value;
    else node.setAttribute(name, value === true ? "" : String(value));
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

function say(text) {
  $("status").textContent = text;
}

async function api(method, path, { body, ifMatch, key } = {}) {
  const headers = { Authorization: `Bearer ${key ?? sessionStorage.getItem(KEY)}` };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  if (ifMatch) headers["If-Match"] = ifMatch;
  let response;
  try {
    response = await fetch(path, {
      method,
      headers,
      body: body === undefined ? undefined : JSON.stringify(body),
      cache: "no-store",
    });
  } catch (error) {
    return { ok: false, status: 0, data: { detail: `the service is unreachable (${error})` } };
  }
  const type = response.headers.get("content-type") || "";
  const text = await response.text();
  let data = text;
  if (type.includes("json") && text) {
    try { data = JSON.parse(text); } catch { data = { detail: text }; }
  }
  return { ok: response.ok, status: response.status, data, etag: response.headers.get("ETag") };
}

function errorText(result) {
  const detail = result.data && result.data.detail;
  if (Array.isArray(detail)) {
    return detail.map((e) => `${(e.loc || []).filter((p) => p !== "body").join(".")}: ${e.msg}`)
      .join("; ");
  }
  return `${result.status}: ${detail ?? result.data}`;
}

const spacePath = (suffix = "") => `/v1/spaces/${encodeURIComponent(state.space)}${suffix}`;

function query(params) {
  const search = new URLSearchParams();
  for (const [name, value] of Object.entries(params)) {
    if (value !== null && value !== undefined && value !== "") search.set(name, value);
  }
  const text = search.toString();
  return text ? `?${text}` : "";
}

// ---- rendering helpers

const OPS = {
  eq: "=", ne: "≠", lt: "<", le: "≤", gt: ">", ge: "≥", in: "in", not_in: "not in",
  contains: "contains", empty: "is empty", nonempty: "is not empty", exists: "is set",
};

export function predicateText(p) {
  if (!p || Object.keys(p).length === 0) return "always";
  if (Array.isArray(p.all)) return p.all.map(wrapped).join(" and ") || "always";
  if (Array.isArray(p.any)) return p.any.map(wrapped).join(" or ") || "never";
  if (p.not !== undefined) return `not ${wrapped(p.not)}`;
  const op = OPS[p.op] ?? p.op;
  if (["empty", "nonempty", "exists"].includes(p.op)) return `${p.key} ${op}`;
  return `${p.key} ${op} ${JSON.stringify(p.value)}`;
}

function wrapped(p) {
  const text = predicateText(p);
  return p && (p.all || p.any) ? `(${text})` : text;
}

function ruleWhen(rule) {
  const actions = rule.actions && rule.actions.length ? rule.actions.join(", ") : "any action";
  const expect = rule.expect ? ` → expect ${rule.expect}` : "";
  const state = rule.when && Object.keys(rule.when).length
    ? `when ${predicateText(rule.when)}` : "in any state";
  return `${actions} ${state}${expect}`;
}

function bar(value, label) {
  const pct = Math.round((value ?? 0) * 100);
  return el("span", { class: "bar-wrap" },
    el("span", { class: "bar", role: "meter", "aria-valuemin": 0, "aria-valuemax": 100,
      "aria-valuenow": pct, "aria-label": label },
    el("span", { class: "fill", style: `width:${pct}%` })),
    el("span", { class: "num", text: `${pct}%` }));
}

function table(headers, rows, caption) {
  return el("table", {},
    caption ? el("caption", { text: caption }) : null,
    el("thead", {}, el("tr", {}, headers.map((h) => el("th", { scope: "col", text: h })))),
    el("tbody", {}, rows));
}

const when = (iso) => (iso ? new Date(iso).toLocaleString() : "");
const fixed = (x, digits = 2) => (x === null || x === undefined ? "–" : Number(x).toFixed(digits));

// ---- sign in

async function signIn(key) {
  $("signin-error").textContent = "";
  const spaces = await api("GET", "/v1/spaces?limit=500", { key });
  if (spaces.status === 401) return refuse("This key is not recognised (unknown or revoked).");
  if (!spaces.ok) return refuse(`Sign-in failed: ${errorText(spaces)}`);
  // Operators and admins may read the metrics; robots and planners may not.
  const probe = await api("GET", "/metrics", { key });
  if (probe.status === 403) {
    return refuse("Refused: this key's role cannot use the console. It needs an operator or " +
      "admin key (robot keys only report experiences; planner keys only read).");
  }
  const keys = await api("GET", "/v1/keys?limit=500", { key });
  state.role = keys.ok ? "admin" : "operator";
  state.keyNames = new Map(keys.ok ? keys.data.items.map((k) => [k.id, k.name || k.prefix]) : []);
  sessionStorage.setItem(KEY, key);
  $("key").value = "";
  $("signin").hidden = true;
  $("app").hidden = false;
  $("session").hidden = false;
  $("keys-tab").hidden = state.role !== "admin";
  $("whoami").textContent = `signed in as ${state.role}`;
  const picker = $("space");
  picker.replaceChildren(...spaces.data.items.map((s) => el("option", { value: s.name, text: s.name })));
  const remembered = sessionStorage.getItem(SPACE);
  if (spaces.data.items.some((s) => s.name === remembered)) picker.value = remembered;
  state.space = picker.value || null;
  if (!state.space) say("No spaces yet: create one through the API.");
  show(state.view);
}

function refuse(text) {
  sessionStorage.removeItem(KEY);
  $("signin-error").textContent = text;
  $("signin").hidden = false;
  $("app").hidden = true;
  $("session").hidden = true;
}

function signOut() {
  sessionStorage.removeItem(KEY);
  location.reload();
}

// ---- views

function show(view) {
  state.view = view;
  say("");
  for (const tab of document.querySelectorAll("[role=tab]")) {
    tab.setAttribute("aria-selected", String(tab.dataset.view === view));
  }
  for (const panel of document.querySelectorAll("[data-view-panel]")) {
    panel.hidden = panel.dataset.viewPanel !== view;
  }
  if (!state.space && view !== "keys") return;
  const loaders = {
    principles: () => loadPrinciples(null, true),
    hypotheses: () => loadHypotheses(null),
    episodes: () => loadEpisodes(null),
    curves: loadCurves,
    config: loadConfig,
    transfer: () => { $("transfer-result").textContent = ""; },
    keys: loadKeys,
  };
  loaders[view]();
}

// Principles: filtered and paged by the service; the sort orders the page in view.
// `note` (what was just done) stays in the status line beside the page count.
async function loadPrinciples(cursor, reset = false, note = "") {
  const p = state.principles;
  if (reset) p.cursors = [null];
  // Only the latest request's answer is shown: a slower answer to an earlier filter or sort
  // must not bring back its rows, nor its cursor for the next page.
  const asked = (p.asked = (p.asked || 0) + 1);
  const order = $("p-sort").value;
  say("Loading principles…");
  const result = await api("GET", spacePath("/principles") + query({
    status: $("p-status").value, action_type: $("p-action").value.trim(),
    limit: $("p-limit").value, cursor, sort: SERVER_SORTS.has(order) ? order : "created",
  }));
  if (asked !== p.asked) return;
  if (!result.ok) return say(`Could not list principles: ${errorText(result)}`);
  p.items = result.data.items;
  p.next = result.data.next_cursor;
  $("p-next").disabled = !p.next;
  $("p-prev").disabled = p.cursors.length < 2;
  renderPrinciples();
  const page = `${p.items.length} principle(s) on page ${p.cursors.length}`;
  say(note ? `${note}. ${page}` : page);
}

// Orders the service keeps across pages; the others sort the page on screen.
const SERVER_SORTS = new Set(["confidence", "support", "contradict", "updated", "created"]);

function sorted(items) {
  const key = $("p-sort").value;
  if (SERVER_SORTS.has(key)) return items;
  const copy = [...items];
  const text = key === "type" || key === "updated_at";
  copy.sort((a, b) => (text ? String(b[key]).localeCompare(String(a[key])) : b[key] - a[key]));
  if (key === "type") copy.reverse();
  return copy;
}

function renderPrinciples() {
  const rows = sorted(state.principles.items).map((rule) => el("tr", { "data-rule": rule.id },
    el("td", {}, el("span", { class: `type type-${rule.type}`, text: rule.type })),
    el("td", { class: "statement", text: rule.statement }),
    el("td", { class: "when", text: ruleWhen(rule) }),
    el("td", {}, bar(rule.confidence, `confidence of ${rule.id}`)),
    el("td", { class: "num", text: `${rule.support} / ${rule.contradict}` }),
    el("td", { class: "num", text: fixed(rule.importance) }),
    el("td", { text: rule.pinned ? `${rule.status}, pinned` : rule.status }),
    el("td", { text: rule.confidence_tier }),
    el("td", { class: "probe", text: rule.probe_due || "" }),
    el("td", { class: "actions" },
      el("button", { type: "button", onclick: () => openEditor(rule.id), text: "Edit" }),
      el("button", { type: "button", onclick: () => change(rule.id, { pinned: !rule.pinned }),
        text: rule.pinned ? "Unpin" : "Pin" }),
      rule.status === "retired"
        ? el("button", { type: "button", onclick: () => change(rule.id, { status: "active" }),
          text: "Restore" })
        : el("button", { type: "button", onclick: () => change(rule.id, { status: "retired" }),
          text: "Retire" }),
      el("button", { type: "button", onclick: () => openHistory(rule.id), text: "History" }),
      el("button", { type: "button", onclick: () => openEvidence(rule.id), text: "Evidence" }),
      el("button", { type: "button", class: "danger", onclick: (e) => remove(rule.id, e.target),
        text: "Delete" }))));
  $("principles-list").replaceChildren(rows.length
    ? table(["Type", "Statement", "Predicate", "Confidence", "Support / contra", "Importance",
      "Status", "Tier", "Probe due", "Actions"], rows, "Principles of this space")
    : el("p", { text: "No principles match." }));
}

async function fresh(id) {
  const result = await api("GET", spacePath(`/principles/${encodeURIComponent(id)}`));
  if (!result.ok) say(`Could not read ${id}: ${errorText(result)}`);
  return result;
}

async function change(id, patch) {
  const current = await fresh(id);
  if (!current.ok) return;
  const result = await api("PATCH", spacePath(`/principles/${encodeURIComponent(id)}`),
    { body: patch, ifMatch: current.etag });
  await reloadPage(result.ok
    ? `Saved ${id}: ${JSON.stringify(patch)}`
    : `Not saved: ${errorText(result)}`);
}

async function remove(id, button) {
  if (button.dataset.armed !== "yes") {
    button.dataset.armed = "yes";
    button.textContent = "Confirm delete";
    return;
  }
  const current = await fresh(id);
  if (!current.ok) return;
  const result = await api("DELETE", spacePath(`/principles/${encodeURIComponent(id)}`),
    { ifMatch: current.etag });
  await reloadPage(result.ok ? `Deleted ${id}` : `Not deleted: ${errorText(result)}`);
}

function reloadPage(note = "") {
  const cursors = state.principles.cursors;
  return loadPrinciples(cursors[cursors.length - 1], false, note);
}

function detail(title, ...body) {
  const panel = $(state.view === "hypotheses" ? "hypothesis-detail" : "rule-detail");
  panel.replaceChildren(el("h3", { text: title }), ...body,
    el("button", { type: "button", onclick: () => panel.replaceChildren(), text: "Close" }));
  panel.focus();
}

async function openEditor(id) {
  const base = await fresh(id);
  if (!base.ok) return;
  const rule = base.data;
  const statement = el("textarea", { id: "edit-statement", rows: 3, cols: 70 });
  statement.value = rule.statement;
  const importance = el("input", { id: "edit-importance", type: "number", step: "0.01",
    min: "0.01", max: "1", value: rule.importance });
  const error = el("p", { class: "error", role: "alert" });
  const form = el("form", { class: "editor" },
    el("label", { for: "edit-statement", text: "Statement" }), statement,
    el("label", { for: "edit-importance", text: "Importance (0 to 1)" }), importance,
    el("button", { type: "submit", text: "Save" }), error);
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const mine = { statement: statement.value, importance: Number(importance.value) };
    await save(id, mine, base.etag, error);
  });
  detail(`Edit ${rule.id}`, form);
  statement.focus();
}

async function save(id, mine, etag, error) {
  const result = await api("PATCH", spacePath(`/principles/${encodeURIComponent(id)}`),
    { body: mine, ifMatch: etag });
  if (result.ok) {
    $("rule-detail").replaceChildren();
    return reloadPage(`Saved ${id}`);
  }
  if (result.status !== 412) {
    error.textContent = errorText(result);
    return;
  }
  const theirs = await fresh(id);
  if (!theirs.ok) return;
  const rows = Object.keys(mine).map((field) => el("tr", {},
    el("th", { scope: "row", text: field }),
    el("td", { class: "theirs", text: String(theirs.data[field]) }),
    el("td", { class: "mine", text: String(mine[field]) })));
  detail(`Conflict on ${id}`,
    el("p", { role: "alert",
      text: "Someone changed this rule since you opened it (412). Choose which version to keep." }),
    table(["Field", "Theirs (stored now)", "Mine (not saved)"], rows),
    el("div", { class: "choice" },
      el("button", { type: "button", onclick: () => save(id, mine, theirs.etag, error),
        text: "Overwrite with mine" }),
      el("button", { type: "button", onclick: () => {
        $("rule-detail").replaceChildren();
        reloadPage(`Kept their version of ${id}`);
      }, text: "Take theirs" })),
    error);
}

// A word-level diff of two texts, from their longest common subsequence.
function wordDiff(before, after) {
  const a = String(before).split(/(\s+)/);
  const b = String(after).split(/(\s+)/);
  const lcs = Array.from({ length: a.length + 1 }, () => new Array(b.length + 1).fill(0));
  for (let i = a.length - 1; i >= 0; i--) {
    for (let j = b.length - 1; j >= 0; j--) {
      lcs[i][j] = a[i] === b[j] ? lcs[i + 1][j + 1] + 1 : Math.max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  const out = [];
  let i = 0;
  let j = 0;
  while (i < a.length || j < b.length) {
    if (i < a.length && j < b.length && a[i] === b[j]) { out.push(a[i]); i++; j++; }
    else if (i < a.length && (j === b.length || lcs[i + 1][j] >= lcs[i][j + 1])) {
      out.push(el("del", { text: a[i++] }));
    } else out.push(el("ins", { text: b[j++] }));
  }
  return lcs[0][0] ? out : [el("del", { text: before }), " → ", el("ins", { text: after })];
}

// Bookkeeping every change moves; the diff shows what a person changed.
const QUIET = new Set(["id", "tier", "version", "created_at", "updated_at", "confidence_tier"]);
const CREATED = ["type", "statement", "actions", "when", "expect", "confidence", "status"];

function fieldDiff(before, after) {
  const fields = !before && after
    ? CREATED.filter((f) => f in after)
    : [...new Set([...Object.keys(before || {}), ...Object.keys(after || {})])];
  const lines = [];
  for (const field of fields) {
    if (QUIET.has(field)) continue;
    const old = before ? before[field] : undefined;
    const now = after ? after[field] : undefined;
    if (JSON.stringify(old) === JSON.stringify(now)) continue;
    const shown = (v) => (field === "when" ? predicateText(v) : JSON.stringify(v));
    let value;
    if (typeof old === "string" && typeof now === "string") value = wordDiff(old, now);
    else if (old === undefined) value = [el("ins", { text: shown(now) })];
    else if (now === undefined) value = [el("del", { text: shown(old) })];
    else value = [el("del", { text: shown(old) }), " → ", el("ins", { text: shown(now) })];
    lines.push(el("li", {}, el("strong", { text: `${field}: ` }), value));
  }
  return el("ul", { class: "diff" }, lines.length ? lines : [el("li", { text: "no field changed" })]);
}

async function openHistory(id) {
  const result = await api("GET", spacePath(`/principles/${encodeURIComponent(id)}/history?limit=100`));
  if (!result.ok) return say(`No history: ${errorText(result)}`);
  const entries = result.data.items.map((c) => {
    const who = c.key_id ? (state.keyNames.get(c.key_id) ?? c.key_id) : "the service";
    return el("li", { class: "change" },
      el("p", {}, el("strong", { text: c.change }), ` by ${who}, ${when(c.at)}`,
        c.imported ? " (imported)" : ""),
      fieldDiff(c.before, c.after));
  });
  detail(`History of ${id}`, el("ol", { class: "history" }, entries));
}

// The experience stream is bounded by the space's n_max, so reading it through in pages of
// 500 (filtered by the rule's actions on the service) is how a rule's evidence is found.
const EVIDENCE_PAGES = 20;

async function openEvidence(id, tier = "principles") {
  const base = await api("GET", spacePath(`/${tier}/${encodeURIComponent(id)}`));
  if (!base.ok) return say(`Could not read ${id}: ${errorText(base)}`);
  const rule = base.data;
  const counted = new Set(rule.evidence_ids);
  const found = [];
  const seen = new Map();
  let scanned = 0;
  for (const type of rule.actions.length ? rule.actions : [null]) {
    let cursor = null;
    for (let page = 0; page < EVIDENCE_PAGES; page++) {
      const result = await api("GET", spacePath("/experiences") + query({ action_type: type, limit: 500, cursor }));
      if (!result.ok) return say(`Could not list experiences: ${errorText(result)}`);
      scanned += result.data.items.length;
      for (const e of result.data.items) seen.set(e.id, e);
      found.push(...result.data.items.filter((e) => matches(rule, e)));
      cursor = result.data.next_cursor;
      if (!cursor) break;
    }
  }
  const verdict = (e) => {
    if (!rule.expect) return "matches";
    return e.eventual_success === (rule.expect === "success") ? "supports" : "contradicts";
  };
  const rows = found.map((e) => el("tr", { "data-experience": e.id },
    el("td", { text: e.episode }), el("td", { class: "num", text: e.step ?? "" }),
    el("td", { text: e.action.text || e.action.type }),
    el("td", { text: e.outcome.success ? "success" : "failure" }),
    el("td", { text: e.eventual_success ? "success" : "failure" }),
    el("td", { class: verdict(e) === "contradicts" ? "against" : "for", text: verdict(e) }),
    el("td", { text: counted.has(e.id) ? "yes" : "" }),
    el("td", { class: "links", text: links(e, seen) }),
    el("td", { class: "frames" }, thumbnails(e))));
  const against = found.filter((e) => verdict(e) === "contradicts").length;
  detail(`Evidence for ${id}`,
    el("p", { text: `${ruleWhen(rule)}. ${found.length} of ${scanned} experience(s) read match: ` +
      `${found.length - against} ${rule.expect ? "support" : "match"}, ${against} contradict.` }),
    rows.length
      ? table(["Episode", "Step", "Action", "Outcome", "Eventual", "Verdict", "In its evidence",
        "Consequence links", "Keyframes"], rows)
      : el("p", { text: "No stored experience matches this rule." }));
}

// What the robot reported of an experience's consequences: the steps its outcome was blamed
// on, those it undid, and the later steps whose outcome is blamed on it.
function links(experience, seen) {
  const name = (id) => {
    const other = seen.get(id);
    return other ? `episode ${other.episode} step ${other.step ?? "?"}` : `experience ${id}`;
  };
  const parts = [];
  for (const id of experience.caused_by || []) parts.push(`blamed on ${name(id)}`);
  for (const id of experience.undoes || []) parts.push(`undoes ${name(id)}`);
  for (const id of experience.consequences || []) parts.push(`led to ${name(id)}`);
  return parts.join("; ");
}

function thumbnails(experience) {
  const frames = (experience.observation && experience.observation.keyframes) || [];
  return frames.map((frame) => {
    const label = `${frame.role} frame of episode ${experience.episode}, step ${experience.step ?? ""}`;
    if (!frame.uri || !frame.uri.startsWith("/v1/")) {
      return el("span", { class: "frame-link", title: frame.uri || "", text: frame.role });
    }
    // Stored frames need the key, which an <img src> cannot send: fetch, then show the blob.
    const image = el("img", { alt: label, width: 64, height: 64, class: "thumb" });
    fetch(frame.uri, { headers: { Authorization: `Bearer ${sessionStorage.getItem(KEY)}` } })
      .then((response) => (response.ok ? response.blob() : null))
      .then((blob) => { if (blob) image.src = URL.createObjectURL(blob); })
      .catch(() => { image.alt = `${label} (not loaded)`; });
    return image;
  });
}

async function loadHypotheses(cursor) {
  const result = await api("GET", spacePath("/hypotheses") + query({ status: "testing", limit: 50, cursor }));
  if (!result.ok) return say(`Could not list hypotheses: ${errorText(result)}`);
  state.hypothesesCursor = result.data.next_cursor;
  $("h-next").disabled = !state.hypothesesCursor;
  const rows = result.data.items.map((h) => el("tr", {},
    el("td", { text: h.type }), el("td", { text: h.statement }), el("td", { text: ruleWhen(h) }),
    el("td", {}, bar(h.confidence, `confidence of ${h.id}`)),
    el("td", { class: "num for", text: h.support }), el("td", { class: "num against", text: h.contradict }),
    el("td", { class: "num", text: h.evidence_ids.length }),
    el("td", {}, el("button", { type: "button", onclick: () => openEvidence(h.id, "hypotheses"),
      text: "Evidence" }))));
  $("hypotheses-list").replaceChildren(rows.length
    ? table(["Type", "Statement", "Predicate", "Confidence", "For", "Against", "Evidence kept",
      "Provenance"], rows,
      "Hypotheses under test")
    : el("p", { text: "No hypotheses under test." }));
  await loadProbes();
}

// Principles due a probe, from the first PROBE_SCAN active principles (most contradicted first:
// a principle whose last observation went against it is the likeliest to be due).
const PROBE_SCAN = 500;

async function loadProbes() {
  const result = await api("GET", spacePath("/principles") + query({
    status: "active", sort: "contradict", limit: PROBE_SCAN,
  }));
  if (!result.ok) return say(`Could not list principles: ${errorText(result)}`);
  const due = result.data.items.filter((rule) => rule.probe_due);
  const rows = due.map((rule) => el("tr", {},
    el("td", { text: rule.type }), el("td", { text: rule.statement }),
    el("td", { text: ruleWhen(rule) }), el("td", { text: rule.probe_due }),
    el("td", { class: "num for", text: rule.support }),
    el("td", { class: "num against", text: rule.contradict }),
    el("td", {}, el("button", { type: "button", onclick: () => openEvidence(rule.id),
      text: "Evidence" }))));
  const scanned = result.data.next_cursor
    ? ` (of the ${result.data.items.length} most contradicted principles)` : "";
  $("probes-list").replaceChildren(rows.length
    ? table(["Type", "Statement", "Predicate", "Why", "For", "Against", "Provenance"], rows,
      `Principles due a targeted test${scanned}`)
    : el("p", { text: `No probe is due${scanned}.` }));
}

async function loadEpisodes(cursor) {
  const result = await api("GET", spacePath("/experiences") + query({
    episode: $("e-episode").value.trim(), success: $("e-success").value, limit: 100, cursor,
  }));
  if (!result.ok) return say(`Could not list experiences: ${errorText(result)}`);
  state.episodesCursor = result.data.next_cursor;
  $("e-next").disabled = !state.episodesCursor;
  const rows = [];
  let episode = null;
  for (const e of result.data.items) {
    if (e.episode !== episode) {
      episode = e.episode;
      rows.push(el("tr", { class: "episode" }, el("th", { colspan: 7, scope: "rowgroup",
        text: `Episode ${episode}` })));
    }
    rows.push(el("tr", {},
      el("td", { class: "num", text: e.step ?? "" }),
      el("td", { text: e.action.text || e.action.type }),
      el("td", { class: e.outcome.success ? "ok" : "bad",
        text: e.outcome.success ? "success" : `failure${e.outcome.fail_tag ? ` (${e.outcome.fail_tag})` : ""}` }),
      el("td", { text: e.eventual_success ? "success" : "failure" }),
      el("td", { class: "num", text: fixed(e.rho) }),
      el("td", { text: e.surprise ? "surprise" : "" }),
      el("td", { text: e.folded ? "folded" : "" })));
  }
  $("episodes-list").replaceChildren(rows.length
    ? table(["Step", "Action", "Outcome", "Eventual", "rho", "Surprise", "Folded"], rows,
      "Experiences by episode")
    : el("p", { text: "No experiences." }));
}

function lineChart(series, title) {
  const width = 640;
  const height = 200;
  const pad = 32;
  const count = Math.max(...series.map((s) => s.points.length), 2);
  const svgNS = "http://www.w3.org/2000/svg";
  const svg = document.createElementNS(svgNS, "svg");
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  svg.setAttribute("role", "img");
  svg.setAttribute("aria-label", title);
  const add = (name, attrs) => {
    const node = document.createElementNS(svgNS, name);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
    svg.append(node);
    return node;
  };
  add("rect", { x: pad, y: 8, width: width - pad - 8, height: height - pad - 8, class: "plot" });
  for (const y of [0, 0.5, 1]) {
    const py = 8 + (1 - y) * (height - pad - 8);
    add("line", { x1: pad, x2: width - 8, y1: py, y2: py, class: "grid" });
    add("text", { x: 4, y: py + 4, class: "axis" }).textContent = y.toFixed(1);
  }
  series.forEach((s) => {
    const points = s.points.map((v, i) => v === null ? null
      : `${pad + (i / (count - 1)) * (width - pad - 8)},${8 + (1 - v) * (height - pad - 8)}`)
      .filter(Boolean).join(" ");
    add("polyline", { points, class: `line ${s.class}`, fill: "none" });
  });
  add("text", { x: pad, y: height - 8, class: "axis" }).textContent = "episode 1";
  add("text", { x: width - 90, y: height - 8, class: "axis" }).textContent = `episode ${count}`;
  const legend = el("p", { class: "legend" },
    series.map((s) => el("span", { class: `key ${s.class}`, text: s.name })));
  return el("figure", {}, svg, el("figcaption", { text: title }), legend);
}

async function loadCurves() {
  const result = await api("GET", spacePath("/stats"));
  if (!result.ok) return say(`Could not read stats: ${errorText(result)}`);
  const stats = result.data;
  const episodes = [...stats.resonance].sort((a, b) => a.number - b.number);
  const rolling = episodes.map((_, i) => {
    const window = episodes.slice(Math.max(0, i - 9), i + 1);
    return window.filter((e) => e.success).length / window.length;
  });
  const tiers = Object.entries(stats.tiers).map(([name, value]) =>
    el("tr", {}, el("th", { scope: "row", text: name.replaceAll("_", " ") }),
      el("td", { class: "num", text: value })));
  const reports = [...stats.reports].slice(-20).reverse().map((r) => el("tr", {},
    el("td", { text: when(r.started_at) }), el("td", { text: r.trigger }),
    el("td", { class: "num", text: r.episode }), el("td", { class: "num", text: r.drafted }),
    el("td", { class: "num", text: r.promoted }), el("td", { class: "num", text: r.refuted }),
    el("td", { class: "num", text: r.demoted })));
  $("curves").replaceChildren(
    episodes.length
      ? lineChart([
        { name: "mean rho", class: "rho", points: episodes.map((e) => e.mean_rho) },
        { name: "success (last 10)", class: "success", points: rolling },
      ], `Resonance and success over ${episodes.length} episodes`)
      : el("p", { text: "No episode has ended yet." }),
    el("div", { class: "side-by-side" },
      table(["Count", "Value"], tiers, "Memory by tier"),
      table(["When", "Trigger", "Episode", "Drafted", "Promoted", "Refuted", "Demoted"], reports,
        "Consolidation reports (latest 20)")));
}

// The config fields that take one of a few words (openapi.yaml, SpaceConfigPatch).
const CHOICES = {
  promotion_test: ["bayes", "wilson"],
  reflection: ["induction", "openai"],
  embedder: ["hashing", "minilm"],
};

async function loadConfig() {
  const result = await api("GET", spacePath());
  if (!result.ok) return say(`Could not read the space: ${errorText(result)}`);
  state.config = { values: result.data.config, etag: result.etag };
  $("config-error").textContent = "";
  const fields = Object.entries(result.data.config).map(([name, value]) => {
    const id = `cfg-${name}`;
    let input;
    if (typeof value === "boolean") {
      input = el("input", { id, name, type: "checkbox", checked: value });
    } else if (typeof value === "number") {
      input = el("input", { id, name, type: "number", step: "any", value });
    } else if (CHOICES[name]) {
      input = el("select", { id, name },
        CHOICES[name].map((choice) => el("option", { value: choice, selected: choice === value,
          text: choice })));
    } else if (typeof value === "string") {
      input = el("input", { id, name, type: "text", value });
    } else {
      input = el("textarea", { id, name, rows: 2, "data-json": "yes" });
      input.value = JSON.stringify(value);
    }
    input.setAttribute("aria-describedby", `${id}-error`);
    return el("div", { class: "field" },
      el("label", { for: id, text: name.replaceAll("_", " ") }), input,
      el("span", { class: "error field-error", id: `${id}-error` }));
  });
  $("config-fields").replaceChildren(...fields);
}

function readConfigForm() {
  const patch = {};
  for (const [name, old] of Object.entries(state.config.values)) {
    const input = $(`cfg-${name}`);
    let value;
    if (input.type === "checkbox") value = input.checked;
    else if (input.tagName === "SELECT") value = input.value;
    else if (input.dataset.json) {
      try { value = JSON.parse(input.value); } catch { throw new Error(`${name}: not valid JSON`); }
    } else if (input.type === "number") {
      value = input.value === "" ? null : Number(input.value);
    } else value = input.value;
    if (JSON.stringify(value) !== JSON.stringify(old)) patch[name] = value;
  }
  return patch;
}

async function saveConfig(event) {
  event.preventDefault();
  for (const node of document.querySelectorAll(".field-error")) node.textContent = "";
  for (const node of document.querySelectorAll("[aria-invalid]")) node.removeAttribute("aria-invalid");
  let patch;
  try { patch = readConfigForm(); } catch (error) {
    $("config-error").textContent = error.message;
    return;
  }
  if (!Object.keys(patch).length) {
    $("config-error").textContent = "Nothing changed.";
    return;
  }
  const result = await api("PATCH", spacePath(), { body: { config: patch }, ifMatch: state.config.etag });
  if (result.ok) {
    await loadConfig();
    say(`Config saved: ${Object.keys(patch).join(", ")}`);
    return;
  }
  $("config-error").textContent = result.status === 412
    ? "The space changed since it was read; the form now shows what is stored."
    : errorText(result);
  if (Array.isArray(result.data.detail)) {
    let first = null;
    for (const e of result.data.detail) {
      const field = (e.loc || []).find((part) => part in state.config.values);
      const slot = field && $(`cfg-${field}-error`);
      if (!slot) continue;
      slot.textContent = e.msg;
      $(`cfg-${field}`).setAttribute("aria-invalid", "true");
      first = first ?? $(`cfg-${field}`);
    }
    if (first) first.focus();
  }
  if (result.status === 412) {
    const message = $("config-error").textContent;
    await loadConfig();
    $("config-error").textContent = message;
  }
}

async function exportSpace() {
  const result = await api("GET", spacePath("/export"));
  if (!result.ok) {
    $("transfer-result").textContent = `Export failed: ${errorText(result)}`;
    return;
  }
  const blob = new Blob([JSON.stringify(result.data, null, 2)], { type: "application/json" });
  const link = el("a", { href: URL.createObjectURL(blob), download: `${state.space}-export.json` });
  document.body.append(link);
  link.click();
  link.remove();
  $("transfer-result").textContent =
    `Exported ${result.data.principles.length} principle(s), ${result.data.hypotheses.length} hypothesis(es).`;
}

async function importFile(event) {
  event.preventDefault();
  const file = $("import-file").files[0];
  if (!file) return;
  let body;
  try { body = JSON.parse(await file.text()); } catch {
    $("transfer-result").textContent = `${file.name} is not JSON.`;
    return;
  }
  const result = await api("POST", spacePath("/import"), { body });
  $("transfer-result").textContent = result.ok
    ? `Imported ${result.data.principles} principle(s) and ${result.data.hypotheses} hypothesis(es); ${result.data.skipped} skipped.`
    : `Import refused: ${errorText(result)}`;
}

async function loadKeys() {
  const result = await api("GET", "/v1/keys?limit=500");
  if (!result.ok) return say(`Could not list keys: ${errorText(result)}`);
  const rows = result.data.items.map((k) => el("tr", {},
    el("td", { text: k.id }), el("td", { text: k.name ?? "" }), el("td", { text: k.prefix }),
    el("td", { text: k.role }), el("td", { text: k.spaces ? k.spaces.join(", ") : "all" }),
    el("td", { text: k.created_by ?? "" }), el("td", { text: when(k.created_at) })));
  $("keys-list").replaceChildren(table(["Id", "Name", "Prefix", "Role", "Spaces", "Created by", "Created"],
    rows, "API keys (secrets are never shown)"));
}

// ---- wiring

function wire() {
  $("signin-form").addEventListener("submit", (event) => {
    event.preventDefault();
    signIn($("key").value.trim());
  });
  $("signout").addEventListener("click", signOut);
  $("space").addEventListener("change", () => {
    state.space = $("space").value;
    sessionStorage.setItem(SPACE, state.space);
    $("rule-detail").replaceChildren();
    show(state.view);
  });
  const tabs = [...document.querySelectorAll("[role=tab]")];
  for (const tab of tabs) {
    tab.addEventListener("click", () => show(tab.dataset.view));
    tab.addEventListener("keydown", (event) => {
      if (event.key !== "ArrowRight" && event.key !== "ArrowLeft") return;
      const visible = tabs.filter((t) => !t.hidden);
      const step = event.key === "ArrowRight" ? 1 : -1;
      const next = visible[(visible.indexOf(tab) + step + visible.length) % visible.length];
      next.focus();
      show(next.dataset.view);
    });
  }
  $("principle-filters").addEventListener("submit", (event) => {
    event.preventDefault();
    loadPrinciples(null, true);
  });
  $("p-sort").addEventListener("change", () => {
    if (SERVER_SORTS.has($("p-sort").value)) loadPrinciples(null, true);
    else renderPrinciples();
  });
  $("p-first").addEventListener("click", () => loadPrinciples(null, true));
  $("p-prev").addEventListener("click", () => {
    state.principles.cursors.pop();
    reloadPage();
  });
  $("p-next").addEventListener("click", () => {
    state.principles.cursors.push(state.principles.next);
    loadPrinciples(state.principles.next);
  });
  $("h-next").addEventListener("click", () => loadHypotheses(state.hypothesesCursor));
  $("episode-filters").addEventListener("submit", (event) => {
    event.preventDefault();
    loadEpisodes(null);
  });
  $("e-next").addEventListener("click", () => loadEpisodes(state.episodesCursor));
  $("config-form").addEventListener("submit", saveConfig);
  $("export").addEventListener("click", exportSpace);
  $("import-form").addEventListener("submit", importFile);
  const key = sessionStorage.getItem(KEY);
  if (key) signIn(key);
}

wire();
