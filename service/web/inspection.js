// One inspection: verdict banner, overlay, characteristics (nonconforming first), disposition,
// report downloads. Every server value is written with textContent (dom.el).
import { api, download, ApiError } from "./api.js";
import { el, clear, fmt, when } from "./dom.js";

const ORDER = { nonconform: 0, inconclusive: 1, conform: 2 };
const REPORTS = [["pdf", "PDF report"], ["csv", "CSV report"], ["qif", "QIF 3 results"]];

export function verdictWord(insp) {
  if (insp.state === "rejected") return "rejected";
  return insp.verdict || insp.state;
}

/** Characteristics sorted: nonconforming, then inconclusive, then conforming (stable). */
export function sortedCharacteristics(result) {
  const chars = (result && result.characteristics) || [];
  return chars.map((c, i) => [c, i])
    .sort((a, b) => (ORDER[a[0].decision] ?? 3) - (ORDER[b[0].decision] ?? 3) || a[1] - b[1])
    .map(([c]) => c);
}

function characteristicsTable(result) {
  const head = ["Characteristic", "Kind", "Value (mm)", "Lower", "Upper", "U (k=2)", "Decision", "Reason"];
  const rows = sortedCharacteristics(result).map((c) =>
    el("tr", { class: `decision-${c.decision}`, "data-name": c.name },
      el("th", { scope: "row", text: c.name }),
      el("td", { text: c.kind }),
      el("td", { class: "num", text: fmt(c.value) }),
      el("td", { class: "num", text: fmt(c.lower) }),
      el("td", { class: "num", text: fmt(c.upper) }),
      el("td", { class: "num", text: fmt(c.U) }),
      el("td", { class: "decision", text: c.decision }),
      el("td", { text: c.reason || "" })));
  return el("div", { class: "table-wrap", role: "region", "aria-label": "Characteristics", tabindex: "0" },
    el("table", { class: "chars" },
      el("caption", { text: "Characteristics (nonconforming first)" }),
      el("thead", {}, el("tr", {}, head.map((h) => el("th", { scope: "col", text: h })))),
      el("tbody", {}, rows)));
}

function dispositionBlock(result) {
  const d = result && result.disposition;
  if (!d) return null;
  return el("section", { class: "disposition", "aria-labelledby": "disp-h" },
    el("h3", { id: "disp-h", text: "Disposition" }),
    el("p", { class: `overall cat-${d.overall}`, text: d.summary }),
    el("ul", {}, d.actions.map((a) => el("li", {},
      el("strong", { text: `${a.characteristic}: ` }), a.instruction))),
    d.remeasure.length ? el("p", { text: `Remeasure: ${d.remeasure.join(", ")}` }) : null);
}

function downloads(insp, note) {
  const base = `/v1/inspections/${insp.id}`;
  const stem = insp.serial ? `${insp.serial}-${insp.side}` : insp.id;
  return el("section", { class: "downloads", "aria-label": "Report downloads" },
    el("h3", { text: "Reports" }),
    REPORTS.map(([ext, label]) => el("button", {
      type: "button", class: "download", "data-format": ext,
      onclick: async () => {
        note.textContent = `downloading ${label}…`;
        try {
          const blob = await download(`${base}/report.${ext}`, `${stem}.${ext}`);
          note.textContent = `${label} downloaded (${blob.size} bytes)`;
        } catch (e) { note.textContent = e instanceof ApiError ? e.explain() : String(e); }
      },
    }, label)));
}

/** Render an inspection into `host` (a container element). */
export function renderInspection(host, insp) {
  clear(host);
  const v = verdictWord(insp);
  const banner = el("div", { class: `verdict ${v}`, role: "status", "data-verdict": v },
    el("span", { class: "word", text: v.toUpperCase() }),
    el("span", { class: "meta", text: [insp.serial && `serial ${insp.serial}`, `side ${insp.side}`,
      insp.station && `station ${insp.station}`, when(insp.completed_at || insp.created_at)].filter(Boolean).join(" · ") }));
  host.append(banner);
  if (insp.state === "rejected" && insp.problem) {
    host.append(el("p", { class: "problem", role: "alert", text: insp.problem.detail || insp.problem.title || "rejected" }));
    return;
  }
  if (insp.state !== "completed") return;
  const failing = sortedCharacteristics(insp.result).filter((c) => c.decision === "nonconform");
  if (failing.length) {
    host.append(el("p", { class: "failing", text: `Nonconforming: ${failing.map((c) => c.name).join(", ")}` }));
  }
  const figure = el("figure", { class: "overlay" }, el("figcaption", { text: "Overlay: measured profile on the tolerance class" }));
  const note = el("p", { class: "note", role: "status", "aria-live": "polite" });
  const grid = el("div", { class: "detail-grid" }, figure,
    el("div", { class: "detail-side" }, dispositionBlock(insp.result), downloads(insp, note), note));
  host.append(grid, characteristicsTable(insp.result));
  api(insp.links.overlay).then(({ body }) => {
    const img = el("img", { alt: `overlay of jaw ${insp.serial || insp.id} (${v}) on its tolerance class` });
    img.src = URL.createObjectURL(body);
    figure.prepend(img);
  }).catch((e) => figure.append(el("p", { text: `overlay: ${e.message}` })));
}
