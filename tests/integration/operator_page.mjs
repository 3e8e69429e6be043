// Drive the operator page in headless Chromium over the DevTools protocol (node >= 20 with
// --experimental-websocket). Usage: node --experimental-websocket operator_page.mjs
//   <devtools port> <api key> <scan path>
// Prints one JSON line: {"verdict": "...", "overlay": true|false, "classes": n, "status": "..."}.
const [port, apiKey, scanPath] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function target() {
  for (let i = 0; i < 100; i++) {
    try {
      const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
      const page = list.find((t) => t.type === "page");
      if (page) return page.webSocketDebuggerUrl;
    } catch (e) { /* not up yet */ }
    await sleep(100);
  }
  throw new Error("no page target");
}

const ws = new WebSocket(await target());
await new Promise((res, rej) => { ws.onopen = res; ws.onerror = rej; });
let seq = 0;
const pending = new Map();
ws.onmessage = (ev) => {
  const msg = JSON.parse(ev.data);
  if (msg.id && pending.has(msg.id)) { pending.get(msg.id)(msg); pending.delete(msg.id); }
};
const send = (method, params = {}) => new Promise((res) => {
  const id = ++seq; pending.set(id, res); ws.send(JSON.stringify({ id, method, params }));
});
const js = async (expr) => (await send("Runtime.evaluate", { expression: expr, awaitPromise: true, returnByValue: true })).result.result.value;
async function until(expr, ms = 60000) {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) { const v = await js(expr); if (v) return v; await sleep(200); }
  return null;
}

await until("document.readyState === 'complete'");
await js(`document.getElementById('apikey').value = ${JSON.stringify(apiKey)}; document.getElementById('savekey').click(); true`);
const classes = await until("document.getElementById('single-class').options.length");
const doc = await send("DOM.getDocument", {});
const node = await send("DOM.querySelector", { nodeId: doc.result.root.nodeId, selector: "#single-scan" });
await send("DOM.setFileInputFiles", { nodeId: node.result.nodeId, files: [scanPath] });
await js("document.getElementById('single-serial').value = 'SN-page'; document.getElementById('single-form').requestSubmit(); true");
const verdict = await until("document.querySelector('#single-result .verdict .word')?.textContent");
const overlay = await until("!!document.querySelector('#single-result figure img') && document.querySelector('#single-result figure img').complete", 30000);
const status = await js("document.getElementById('single-status').textContent");
console.log(JSON.stringify({ verdict, overlay: !!overlay, classes, status }));
ws.close();
process.exit(0);
