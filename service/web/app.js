// The operator station page: sign-in, tabs, classes by part and design name, single upload.
import { api, upload, setKey, getKey, newKey, sleep, ApiError } from "./api.js";
import { $, el, clear, say } from "./dom.js";
import { renderInspection } from "./inspection.js";
import { initBatch } from "./batch.js";
import { initHistory, openInspection } from "./history.js";

export const state = { classes: [], station: null };

// --- tabs (WAI-ARIA tabs pattern: arrows, Home/End move between tabs) ----------------------
function initTabs() {
  const tabs = [...document.querySelectorAll('[role="tab"]')];
  const select = (tab) => {
    for (const t of tabs) {
      const on = t === tab;
      t.setAttribute("aria-selected", String(on));
      t.tabIndex = on ? 0 : -1;
      $(t.getAttribute("aria-controls")).hidden = !on;
    }
    tab.dispatchEvent(new CustomEvent("tabshown", { bubbles: true }));
  };
  for (const t of tabs) {
    t.addEventListener("click", () => select(t));
    t.addEventListener("keydown", (e) => {
      const i = tabs.indexOf(t);
      const j = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: tabs.length - 1 }[e.key];
      if (j === undefined) return;
      e.preventDefault();
      const next = tabs[(j + tabs.length) % tabs.length];
      select(next); next.focus();
    });
  }
  return select;
}
export let selectTab = () => {};

// --- classes, named by part and design --------------------------------------------------------
async function all(path) {
  const out = [];
  let cursor = null;
  do {
    const sep = path.includes("?") ? "&" : "?";
    const { body } = await api(`${path}${sep}limit=500${cursor ? `&cursor=${encodeURIComponent(cursor)}` : ""}`);
    out.push(...body.data); cursor = body.next_cursor;
  } while (cursor);
  return out;
}

export function classLabel(c) {
  const lam = c.lambda_max === null || c.lambda_max === undefined ? "empty class" : `λmax ${c.lambda_max.toFixed(3)} mm`;
  return `${c.part_name} — ${c.design_name} · t ${c.t_vertex}/${c.t_profile} mm · ${lam} · rev ${c.revision.slice(0, 8)}`;
}

async function loadClasses() {
  const [classes, designs, parts] = await Promise.all([all("/v1/tolerance-classes"), all("/v1/designs"), all("/v1/parts")]);
  const designById = new Map(designs.map((d) => [d.id, d]));
  const partById = new Map(parts.map((p) => [p.id, p]));
  state.classes = classes.map((c) => {
    const d = designById.get(c.design_id);
    const p = d && partById.get(d.part_id);
    const doc = c.document || {};
    return Object.assign({}, c, {
      design_name: (d && d.name) || doc.design_name || `design ${c.design_id.slice(0, 8)}`,
      part_name: (p && p.name) || doc.part_name || "part ?",
    });
  }).sort((a, b) => classLabel(a).localeCompare(classLabel(b)));
  for (const sel of document.querySelectorAll("select.classes")) {
    clear(sel);
    for (const c of state.classes) sel.append(el("option", { value: c.revision, text: classLabel(c) }));
  }
  return state.classes.length;
}

async function loadStations() {
  try {
    const stations = await all("/v1/stations");
    const list = $("station-names");
    clear(list);
    for (const s of stations) list.append(el("option", { value: s.name, text: s.description || s.name }));
  } catch { /* an older server without stations: free text only */ }
}

// --- sign-in ------------------------------------------------------------------------------------
async function signIn(k) {
  setKey(k);
  say($("keystate"), "checking the key…");
  try {
    const n = await loadClasses();
    await loadStations();
    say($("keystate"), `signed in · ${n} tolerance class${n === 1 ? "" : "es"}`, "ok");
    document.body.dataset.signedIn = "yes";
    $("main").hidden = false;
    selectTab($("tab-single"));
  } catch (e) {
    document.body.dataset.signedIn = "no";
    $("main").hidden = true;
    say($("keystate"), e instanceof ApiError && e.status === 401 ? "key not accepted" : `cannot sign in: ${e.message}`, "err");
  }
}

// --- single upload ------------------------------------------------------------------------------
async function waitForJob(jobUrl, bar, status) {
  for (;;) {
    const { body: job } = await api(jobUrl);
    bar.value = job.progress;
    say(status, `inspecting: ${job.stage || job.state} ${(100 * job.progress).toFixed(0)} %`);
    if (job.state === "succeeded" || job.state === "failed") return job;
    await sleep(700);
  }
}

function initSingle() {
  $("single-form").addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const file = $("single-scan").files[0];
    const status = $("single-status"), bar = $("single-progress"), out = $("single-result");
    if (!file) { say(status, "choose a scan file", "err"); return; }
    const form = new FormData();
    form.append("class_revision", $("single-class").value);
    form.append("side", $("single-side").value);
    for (const f of ["serial", "station", "operator", "lot"]) {
      const v = $(`single-${f}`).value.trim();
      if (v) form.append(f, v);
    }
    form.append("scan", file, file.name);
    clear(out); bar.value = 0; bar.hidden = false;
    $("single-submit").disabled = true;
    try {
      say(status, "uploading 0 %");
      const r = await upload("/v1/inspections", form, {
        idempotencyKey: newKey(),
        onProgress: (f) => { bar.value = f * 0.5; say(status, `uploading ${(100 * f).toFixed(0)} %`); },
      });
      let insp = r.body;
      if (r.status === 202) {
        await waitForJob(r.location, bar, status);
        insp = (await api(insp.links.self)).body;
      }
      bar.value = 1;
      say(status, `done: ${insp.verdict || insp.state}`, "ok");
      renderInspection(out, insp);
      out.focus();
    } catch (e) {
      say(status, e instanceof ApiError ? e.explain() : String(e), "err");
    } finally {
      $("single-submit").disabled = false;
    }
  });
}

// --- start ----------------------------------------------------------------------------------------
selectTab = initTabs();
initSingle();
initBatch(state);
initHistory();
$("signin").addEventListener("submit", (ev) => { ev.preventDefault(); signIn($("apikey").value.trim()); });
$("signout").addEventListener("click", () => { setKey(""); $("apikey").value = ""; $("main").hidden = true; say($("keystate"), "signed out"); document.body.dataset.signedIn = "no"; });
if (getKey()) { $("apikey").value = getKey(); signIn(getKey()); }
window.jawqc = { openInspection };
