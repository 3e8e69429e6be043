// The API client of the page: the key from sign-in, JSON and problem+json, upload progress.

let key = sessionStorage.getItem("jawqc-key") || "";

export const getKey = () => key;
export function setKey(k) { key = k; if (k) sessionStorage.setItem("jawqc-key", k); else sessionStorage.removeItem("jawqc-key"); }

export class ApiError extends Error {
  constructor(status, body) {
    const msg = (body && (body.detail || body.title)) || `HTTP ${status}`;
    super(msg);
    this.status = status;
    this.body = body;
  }
  /** The problem's detail plus each named field's message (validation errors). */
  explain() {
    const errs = (this.body && Array.isArray(this.body.errors)) ? this.body.errors : [];
    const parts = errs.map((e) => [e.field || e.file || e.row, e.message].filter((x) => x !== undefined).join(": "));
    return [this.message, ...parts].join(" — ");
  }
}

function parse(text, type) {
  if (type.includes("json")) { try { return JSON.parse(text); } catch { return null; } }
  return text;
}

export async function api(path, opts = {}) {
  const headers = Object.assign({ "X-API-Key": key }, opts.headers || {});
  const r = await fetch(path, Object.assign({}, opts, { headers }));
  const type = r.headers.get("content-type") || "";
  const body = type.includes("json") ? await r.json().catch(() => null) : await r.blob();
  if (!r.ok) throw new ApiError(r.status, body);
  return { status: r.status, headers: r.headers, body };
}

/** POST a FormData with upload progress (fetch cannot report it): onProgress(0..1). */
export function upload(path, form, { onProgress, idempotencyKey } = {}) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", path);
    xhr.setRequestHeader("X-API-Key", key);
    if (idempotencyKey) xhr.setRequestHeader("Idempotency-Key", idempotencyKey);
    xhr.upload.onprogress = (e) => { if (e.lengthComputable && onProgress) onProgress(e.loaded / e.total); };
    xhr.onerror = () => reject(new ApiError(0, { detail: "network error: the server did not answer" }));
    xhr.onload = () => {
      const body = parse(xhr.responseText, xhr.getResponseHeader("content-type") || "");
      if (xhr.status >= 200 && xhr.status < 300) {
        resolve({ status: xhr.status, body, location: xhr.getResponseHeader("Location") });
      } else reject(new ApiError(xhr.status, body));
    };
    xhr.send(form);
  });
}

export const newKey = () => (crypto.randomUUID ? crypto.randomUUID() : `${Date.now()}-${Math.random()}`);
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** Download a protected file (the key is a header, so a plain link cannot carry it). */
export async function download(path, filename) {
  const { body } = await api(path);
  const url = URL.createObjectURL(body);
  const a = document.createElement("a");
  a.href = url; a.download = filename;
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
  return body;
}
