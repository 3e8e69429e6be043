// Batch upload: several scans (or one zip) with a manifest filled in here or uploaded; per-file
// upload and inspection progress, live verdicts, the batch report (POST/GET /v1/batches).
import { api, upload, download, newKey, sleep, ApiError } from "./api.js";
import { $, el, clear, say } from "./dom.js";

const isZip = (f) => /\.zip$/i.test(f.name);

function csvCell(v) {
  const s = String(v ?? "");
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** The manifest CSV of the rows filled in on the page. */
export function manifestCsv(rows) {
  const cols = ["file", "side", "serial", "station", "operator", "lot"];
  return [cols.join(","), ...rows.map((r) => cols.map((c) => csvCell(r[c])).join(","))].join("\r\n") + "\r\n";
}

function manifestRows() {
  return [...document.querySelectorAll("#batch-rows tr")].map((tr) => ({
    file: tr.dataset.file,
    side: tr.querySelector("select").value,
    serial: tr.querySelector("input.serial").value.trim(),
    station: $("batch-station").value.trim(),
    operator: $("batch-operator").value.trim(),
    lot: $("batch-lot").value.trim(),
  }));
}

function guessSerial(name) { return name.replace(/\.[^.]+$/, ""); }
function guessSide(name) { return /(^|[^a-z])(left|l)([^a-z]|$)/i.test(name) ? "left" : "right"; }

function fillRows(files) {
  const body = clear($("batch-rows"));
  const zip = files.some(isZip);
  $("batch-manifest-table").hidden = zip || files.length === 0;
  $("batch-zip-note").hidden = !zip;
  if (zip) return;
  files.forEach((f, i) => {
    const sideId = `batch-side-${i}`, serialId = `batch-serial-${i}`;
    body.append(el("tr", { "data-file": f.name },
      el("th", { scope: "row", text: f.name }),
      el("td", {}, el("label", { for: sideId, class: "sr-only", text: `side of ${f.name}` }),
        el("select", { id: sideId }, el("option", { value: "right", text: "right" }), el("option", { value: "left", text: "left" }))),
      el("td", {}, el("label", { for: serialId, class: "sr-only", text: `serial of ${f.name}` }),
        el("input", { id: serialId, class: "serial", required: true, value: guessSerial(f.name) }))));
    body.lastChild.querySelector("select").value = guessSide(f.name);
  });
}

function itemRow(item) {
  const v = item.state === "refused" ? "refused" : (item.verdict || item.state || "queued");
  const bar = el("progress", { max: "1", value: String(item.progress ?? 0), "aria-label": `progress of ${item.file}` });
  const reason = item.problem ? (item.problem.detail || item.problem.title || "") : "";
  const open = item.inspection_id ? el("button", { type: "button", class: "link", onclick: () => window.jawqc.openInspection(item.inspection_id) }, "open") : "";
  return el("tr", { "data-file": item.file, class: `verdict-row ${v}` },
    el("th", { scope: "row", text: item.file }),
    el("td", { text: item.serial }), el("td", { text: item.side }),
    el("td", {}, bar),
    el("td", { class: `v ${v}`, "data-verdict": v, text: v.toUpperCase() }),
    el("td", { text: reason }), el("td", {}, open));
}

function renderBatch(b) {
  const host = clear($("batch-items"));
  const c = b.counts || {};
  const byV = c.by_verdict || {}, byS = c.by_state || {};
  say($("batch-status"), `batch ${b.state}: ${Math.round(100 * (b.progress || 0))} % · pass ${byV.pass || 0} · fail ${byV.fail || 0} · inconclusive ${byV.inconclusive || 0} · rejected ${byS.rejected || 0} · refused ${byS.refused || 0}`, b.state === "completed" ? "ok" : "");
  host.append(el("table", { class: "items" },
    el("caption", { text: "Items (manifest order)" }),
    el("thead", {}, el("tr", {}, ["File", "Serial", "Side", "Progress", "Verdict", "Problem", ""].map((h) => el("th", { scope: "col", text: h })))),
    el("tbody", {}, (b.items || []).map(itemRow))));
  const reports = clear($("batch-reports"));
  if (b.state === "completed") {
    reports.append(el("h3", { text: "Batch report" }), ...[["pdf", "PDF"], ["csv", "CSV"], ["json", "JSON"]].map(([ext, label]) =>
      el("button", { type: "button", class: "download", "data-format": ext, onclick: async () => {
        try { const blob = await download(`/v1/batches/${b.id}/report.${ext}`, `batch-${b.id.slice(0, 8)}.${ext}`);
          say($("batch-status"), `batch ${label} report downloaded (${blob.size} bytes)`, "ok");
        } catch (e) { say($("batch-status"), e instanceof ApiError ? e.explain() : String(e), "err"); }
      } }, `${label} report`)));
  }
}

function uploadRows(files) {
  // per-file upload progress from the byte offsets of the multipart body (files in order)
  const host = clear($("batch-items"));
  const bars = files.map((f) => el("progress", { max: "1", value: "0", "aria-label": `upload of ${f.name}` }));
  host.append(el("table", { class: "items" }, el("caption", { text: "Uploading" }),
    el("tbody", {}, files.map((f, i) => el("tr", {}, el("th", { scope: "row", text: f.name }), el("td", {}, bars[i]))))));
  const total = files.reduce((s, f) => s + f.size, 0) || 1;
  return (frac) => {
    let left = frac * total;
    files.forEach((f, i) => { const got = Math.max(0, Math.min(f.size, left)); bars[i].value = f.size ? got / f.size : 1; left -= f.size; });
  };
}

export function initBatch() {
  $("batch-files").addEventListener("change", () => fillRows([...$("batch-files").files]));
  $("batch-form").addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const files = [...$("batch-files").files];
    const status = $("batch-status");
    if (!files.length) { say(status, "choose scan files or a zip", "err"); return; }
    const form = new FormData();
    form.append("class_revision", $("batch-class").value);
    const zip = files.find(isZip);
    const uploaded = $("batch-manifest").files[0];
    if (zip) {
      if (files.length > 1) { say(status, "a zip goes alone (its manifest.csv names the scans)", "err"); return; }
      form.append("archive", zip, zip.name);
    } else {
      if (uploaded) form.append("manifest", uploaded, uploaded.name);
      else form.append("manifest", new Blob([manifestCsv(manifestRows())], { type: "text/csv" }), "manifest.csv");
      for (const f of files) form.append("scan", f, f.name);
    }
    $("batch-submit").disabled = true;
    clear($("batch-reports"));
    try {
      const progress = uploadRows(files);
      const r = await upload("/v1/batches", form, {
        idempotencyKey: newKey(),
        onProgress: (f) => { progress(f); say(status, `uploading ${(100 * f).toFixed(0)} %`); },
      });
      let b = r.body;
      renderBatch(b);
      while (b.state !== "completed") {
        await sleep(800);
        b = (await api(`/v1/batches/${b.id}`)).body;
        renderBatch(b);
      }
    } catch (e) {
      say(status, e instanceof ApiError ? e.explain() : String(e), "err");
    } finally {
      $("batch-submit").disabled = false;
    }
  });
}
