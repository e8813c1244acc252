// The session autosaved in localStorage (key kKey): which mesh (gallery name, URL, or — for files up
// to kMaxStoredBytes — the file itself), the design JSON, the views and when. Written after every edit;
// offered back after a reload or a crash. Storage that is full or disabled is reported, never thrown.

export const kKey = 'metricframe.session.v1';
const kMaxStoredBytes = 2 * 1024 * 1024;   // localStorage holds ~5 MB per origin; base64 grows 4/3

export function saveSession(storage, { mesh, design, views }) {
  const entry = { savedAt: new Date().toISOString(), mesh: { name: mesh.name, source: mesh.source }, design, views };
  if (mesh.source.kind === 'file') {
    if (mesh.bytes.length > kMaxStoredBytes) entry.mesh.source = { kind: 'file-too-large' };
    else entry.mesh.bytes = toBase64(mesh.bytes);
  }
  try {
    storage.setItem(kKey, JSON.stringify(entry));
    return null;
  } catch (e) {
    return `the session could not be autosaved (${e && e.name === 'QuotaExceededError' ? 'browser storage is full' : 'browser storage is unavailable'})`;
  }
}

// → the stored entry or null (absent, unreadable or from another format).
export function loadSession(storage) {
  let text = null;
  try { text = storage.getItem(kKey); } catch { return null; }
  if (!text) return null;
  try {
    const e = JSON.parse(text);
    if (!e || typeof e !== 'object' || !e.mesh || typeof e.mesh.name !== 'string' || !e.design) return null;
    if (e.mesh.bytes) e.mesh.bytes = fromBase64(e.mesh.bytes);
    return e;
  } catch { return null; }
}

export function clearSession(storage) { try { storage.removeItem(kKey); } catch { /* nothing to clear */ } }

function toBase64(bytes) {
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}
function fromBase64(text) {
  const s = atob(text);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}
