// Drive the operator station page through its flows in headless Chromium over the DevTools
// protocol (node >= 20 with --experimental-websocket; no browser download, no npm packages).
// Usage: node --experimental-websocket station_page.mjs <devtools port> <base url> <api key>
//   <samples dir> <artifacts dir> <downloads dir>
// Prints one JSON line with what the page showed in each flow; screenshots go to <artifacts>.
import { writeFileSync } from "node:fs";
import { join } from "node:path";

const [port, base, apiKey, samples, artifacts, downloads] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function target() {
  for (let i = 0; i < 100; i++) {
    try {
      const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
      const page = list.find((t) => t.type === "page");
      if (page) return page.webSocketDebuggerUrl;
    } catch { /* not up yet */ }
    await sleep(100);
  }
  throw new Error("no page target");
}

const ws = new WebSocket(await target());
await new Promise((res, rej) => { ws.onopen = res; ws.onerror = rej; });
let seq = 0;
const pending = new Map();
const consoleErrors = [];
ws.onmessage = (ev) => {
  const msg = JSON.parse(ev.data);
  if (msg.id && pending.has(msg.id)) { pending.get(msg.id)(msg); pending.delete(msg.id); }
  if (msg.method === "Runtime.exceptionThrown") consoleErrors.push(msg.params.exceptionDetails.text + " " + JSON.stringify(msg.params.exceptionDetails.exception?.description || ""));
  // network answers (the deliberate 401 of a wrong key, a missing favicon) are not page errors
  if (msg.method === "Log.entryAdded" && msg.params.entry.level === "error" && msg.params.entry.source !== "network") consoleErrors.push(msg.params.entry.text);
};
const send = (method, params = {}) => new Promise((res) => {
  const id = ++seq; pending.set(id, res); ws.send(JSON.stringify({ id, method, params }));
});
async function js(expr) {
  const r = await send("Runtime.evaluate", { expression: expr, awaitPromise: true, returnByValue: true });
  if (r.result.exceptionDetails) throw new Error(`${expr}: ${JSON.stringify(r.result.exceptionDetails)}`);
  return r.result.result.value;
}
async function until(expr, ms = 180000) {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) { const v = await js(expr); if (v) return v; await sleep(250); }
  const said = await js("[...document.querySelectorAll('[role=status]')].map((n) => n.id + ': ' + n.textContent).join(' | ')");
  throw new Error(`timed out waiting for ${expr}; the page says: ${said}`);
}
async function viewport(width, height) {
  await send("Emulation.setDeviceMetricsOverride", { width, height, deviceScaleFactor: 1, mobile: false });
}
async function shot(name, full = false) {
  const params = { format: "png" };
  if (full) {
    const m = await send("Page.getLayoutMetrics");
    const { width, height } = m.result.cssContentSize;
    params.captureBeyondViewport = true;
    params.clip = { x: 0, y: 0, width, height: Math.min(height, 4000), scale: 1 };
  }
  const r = await send("Page.captureScreenshot", params);
  writeFileSync(join(artifacts, `${name}.png`), Buffer.from(r.result.data, "base64"));
}
async function setFiles(selector, files) {
  const doc = await send("DOM.getDocument", { depth: 0 });
  const node = await send("DOM.querySelector", { nodeId: doc.result.root.nodeId, selector });
  await send("DOM.setFileInputFiles", { nodeId: node.result.nodeId, files });
}
// keyboard: a real key press through the input pipeline
async function key(k, code, keyCode) {
  await send("Input.dispatchKeyEvent", { type: "keyDown", key: k, code, windowsVirtualKeyCode: keyCode });
  await send("Input.dispatchKeyEvent", { type: "keyUp", key: k, code, windowsVirtualKeyCode: keyCode });
}
const seen = {};

await send("Runtime.enable"); await send("Log.enable"); await send("Page.enable");
await send("Browser.setDownloadBehavior", { behavior: "allow", downloadPath: downloads, eventsEnabled: true });
await viewport(1280, 800);
await send("Page.navigate", { url: `${base}/` });
await until("document.readyState === 'complete' && !!document.getElementById('signin')");

// --- sign-in --------------------------------------------------------------------------------
await js(`document.getElementById('apikey').value = 'jawqc_000000000000_wrong'; document.getElementById('signin').requestSubmit(); true`);
seen.badKey = await until("document.getElementById('keystate').dataset.kind === 'err' && document.getElementById('keystate').textContent");
await js(`document.getElementById('apikey').value = ${JSON.stringify(apiKey)}; document.getElementById('signin').requestSubmit(); true`);
await until("document.getElementById('single-class').options.length > 0");
seen.classLabels = await js("[...document.getElementById('single-class').options].map((o) => o.textContent)");
await shot("01-signed-in");

// --- single upload -> PASS ------------------------------------------------------------------
async function single(file, serial) {
  await js(`document.getElementById('single-result').replaceChildren(); true`);
  await setFiles("#single-scan", [join(samples, file)]);
  await js(`document.getElementById('single-serial').value = ${JSON.stringify(serial)};
            document.getElementById('single-side').value = 'right';
            document.getElementById('single-form').requestSubmit(); true`);
  await until("document.querySelector('#single-result .verdict')");
  await until("!!document.querySelector('#single-result figure img') && document.querySelector('#single-result figure img').complete && document.querySelector('#single-result figure img').naturalWidth > 0", 30000);
  return js(`(() => {
    const rows = [...document.querySelectorAll('#single-result table.chars tbody tr')];
    const first = rows[0];
    const r = first ? first.getBoundingClientRect() : null;
    return {
      verdict: document.querySelector('#single-result .verdict').dataset.verdict,
      banner: document.querySelector('#single-result .verdict .word').textContent,
      status: document.getElementById('single-status').textContent,
      progress: document.getElementById('single-progress').value,
      decisions: rows.map((tr) => tr.querySelector('td.decision').textContent),
      firstRow: first ? first.dataset.name : null,
      firstRowColour: first ? getComputedStyle(first.querySelector('td.decision')).backgroundColor : null,
      failingLine: document.querySelector('#single-result .failing')?.textContent || null,
      disposition: document.querySelector('#single-result .disposition .overall')?.textContent || null,
      downloads: [...document.querySelectorAll('#single-result .downloads button')].map((b) => b.textContent),
    };
  })()`);
}
seen.pass = await single("seed-right-good.ply", "SN-GOOD-1");
await shot("02-single-pass");
seen.fail = await single("seed-right-bad-profile.xyz", "SN-BAD-1");
// the failing characteristic must be on screen once its table is scrolled to
seen.failVisible = await js(`(() => { const tr = document.querySelector('#single-result tr.decision-nonconform');
  if (!tr) return false; tr.scrollIntoView({ block: 'center' }); const r = tr.getBoundingClientRect();
  return r.top >= 0 && r.bottom <= innerHeight && r.width > 0 && getComputedStyle(tr).visibility === 'visible'; })()`);
await shot("03-single-fail");
await js("window.scrollTo(0, 0); true");
await shot("03b-single-fail-top");

// --- a report download (PDF) ------------------------------------------------------------------
await js("document.querySelector('#single-result .downloads button[data-format=pdf]').click(); true");
seen.downloadNote = await until("/downloaded/.test(document.querySelector('#single-result .note').textContent) && document.querySelector('#single-result .note').textContent");

// --- batch ------------------------------------------------------------------------------------
await js("document.getElementById('tab-batch').click(); true");
await setFiles("#batch-files", [join(samples, "seed-right-good.ply"), join(samples, "seed-left-good.pcd"), join(samples, "seed-right-bad-profile.xyz")]);
await until("document.querySelectorAll('#batch-rows tr').length === 3");
seen.batchManifest = await js("[...document.querySelectorAll('#batch-rows tr')].map((tr) => [tr.dataset.file, tr.querySelector('select').value, tr.querySelector('input').value])");
await js("document.getElementById('batch-station').value = 'QC-1'; document.getElementById('batch-form').requestSubmit(); true");
await until("/completed/.test(document.getElementById('batch-status').textContent)", 180000);
seen.batch = await js(`[...document.querySelectorAll('#batch-items tbody tr')].map((tr) => [tr.dataset.file, tr.querySelector('td.v').dataset.verdict])`);
seen.batchStatus = await js("document.getElementById('batch-status').textContent");
seen.batchReports = await js("[...document.querySelectorAll('#batch-reports button')].map((b) => b.textContent)");
await shot("04-batch", true);
await viewport(820, 1180); // tablet portrait
await sleep(300);
await shot("04b-batch-tablet");
seen.tabletOverflow = await js("document.documentElement.scrollWidth > innerWidth + 1");
await viewport(1280, 800);

// --- history: keyboard to the tab, filter by verdict, open a row with Enter ---------------------
await js("document.getElementById('tab-batch').focus(); true");
await key("ArrowRight", "ArrowRight", 39);
seen.historyTabByKeyboard = await until("document.getElementById('tab-history').getAttribute('aria-selected') === 'true' && document.activeElement.id === 'tab-history'");
await until("document.querySelectorAll('#hist-rows tr').length > 0");
seen.historyAll = await js("document.querySelectorAll('#hist-rows tr').length");
await js("document.getElementById('hist-verdict').value = 'fail'; document.getElementById('hist-form').requestSubmit(); true");
await until("/inspection/.test(document.getElementById('hist-status').textContent) && [...document.querySelectorAll('#hist-rows tr')].every((tr) => tr.classList.contains('fail'))");
seen.historyFail = await js("[...document.querySelectorAll('#hist-rows tr')].map((tr) => [tr.querySelector('th').textContent, tr.querySelector('td.v').textContent])");
await js("document.getElementById('hist-serial').value = 'SN-GOOD-1'; document.getElementById('hist-verdict').value = ''; document.getElementById('hist-form').requestSubmit(); true");
await until("document.querySelectorAll('#hist-rows tr').length === 1 && document.querySelector('#hist-rows th').textContent === 'SN-GOOD-1'");
await js("document.querySelector('#hist-rows tr').focus(); true");
await key("Enter", "Enter", 13);
await until("!!document.querySelector('#hist-detail .verdict')");
seen.historyDetail = await js("document.querySelector('#hist-detail .verdict').dataset.verdict");
await until("!!document.querySelector('#hist-detail figure img') && document.querySelector('#hist-detail figure img').naturalWidth > 0", 30000);
await shot("05-history", true);

// --- server text is never parsed as HTML --------------------------------------------------------
seen.innerHTMLUsed = await js("fetch('/web/app.js').then((r) => r.text())").then((t) => /innerHTML/.test(t));
seen.consoleErrors = consoleErrors;
console.log(JSON.stringify(seen));
ws.close();
process.exit(0);
