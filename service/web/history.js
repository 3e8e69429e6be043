// History: recent inspections, filtered (serial, station, verdict, date) and paged by cursor;
// a click (or Enter) on a row opens its detail.
import { api, ApiError } from "./api.js";
import { $, el, clear, say, when } from "./dom.js";
import { renderInspection, verdictWord } from "./inspection.js";

const PAGE = 20;
let cursors = [null]; // cursor of each page visited; the last is the current page's

function query(cursor) {
  const q = new URLSearchParams({ limit: String(PAGE) });
  for (const f of ["serial", "station", "verdict"]) {
    const v = $(`hist-${f}`).value.trim();
    if (v) q.set(f, v);
  }
  const from = $("hist-from").value, to = $("hist-to").value;
  // the dates are the operator's local days: [from 00:00, to + 1 day 00:00)
  if (from) q.set("created_after", new Date(`${from}T00:00:00`).toISOString());
  if (to) { const d = new Date(`${to}T00:00:00`); d.setDate(d.getDate() + 1); q.set("created_before", d.toISOString()); }
  if (cursor) q.set("cursor", cursor);
  return q;
}

export async function openInspection(id) {
  const host = $("hist-detail");
  try {
    const { body } = await api(`/v1/inspections/${encodeURIComponent(id)}`);
    renderInspection(host, body);
    host.hidden = false;
    host.focus();
  } catch (e) {
    say($("hist-status"), e instanceof ApiError ? e.explain() : String(e), "err");
  }
}

async function load() {
  const status = $("hist-status");
  say(status, "loading…");
  try {
    const { body } = await api(`/v1/inspections?${query(cursors[cursors.length - 1])}`);
    const rows = body.data.map((i) => {
      const v = verdictWord(i);
      const tr = el("tr", { tabindex: "0", class: `hist-row ${v}`, "data-id": i.id, "aria-label": `open inspection ${i.serial || i.id}` },
        el("td", { text: when(i.created_at) }), el("th", { scope: "row", text: i.serial || "—" }),
        el("td", { text: i.side }), el("td", { text: i.station || "—" }), el("td", { text: i.operator || "—" }),
        el("td", { class: `v ${v}`, text: v.toUpperCase() }), el("td", { text: i.lot || "—" }));
      tr.addEventListener("click", () => openInspection(i.id));
      tr.addEventListener("keydown", (e) => { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); openInspection(i.id); } });
      return tr;
    });
    clear($("hist-rows")).append(...rows);
    const page = cursors.length;
    const first = (page - 1) * PAGE + (rows.length ? 1 : 0);
    say(status, `${body.count} inspection${body.count === 1 ? "" : "s"} · showing ${first}–${(page - 1) * PAGE + rows.length} · page ${page}`);
    $("hist-prev").disabled = page === 1;
    $("hist-next").disabled = !body.next_cursor;
    $("hist-next").dataset.cursor = body.next_cursor || "";
  } catch (e) {
    say(status, e instanceof ApiError ? e.explain() : String(e), "err");
  }
}

export function initHistory() {
  $("hist-form").addEventListener("submit", (ev) => { ev.preventDefault(); cursors = [null]; $("hist-detail").hidden = true; load(); });
  $("hist-form").addEventListener("reset", () => { setTimeout(() => { cursors = [null]; load(); }, 0); });
  $("hist-next").addEventListener("click", () => { cursors.push($("hist-next").dataset.cursor); load(); });
  $("hist-prev").addEventListener("click", () => { if (cursors.length > 1) { cursors.pop(); load(); } });
  $("tab-history").addEventListener("tabshown", () => { cursors = [null]; load(); });
}
