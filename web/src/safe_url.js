// Validation of what a URL parameter or an element attribute may ask for. Only gallery names and
// http(s) URLs (absolute, or relative to the page) are fetched; anything else (javascript:, data:,
// file:, over-long strings) is refused with a message naming the parameter.

const kMaxUrlLength = 2048;

// → {url: URL} or {error: string}
export function checkFetchUrl(value, what, base) {
  if (typeof value !== 'string' || !value.trim()) return { error: `${what}: empty` };
  if (value.length > kMaxUrlLength) return { error: `${what}: longer than ${kMaxUrlLength} characters` };
  let url;
  try { url = new URL(value, base); } catch { return { error: `${what}: not a valid URL` }; }
  if (url.protocol !== 'http:' && url.protocol !== 'https:') return { error: `${what}: only http(s) URLs are fetched (got ${url.protocol})` };
  if (url.username || url.password) return { error: `${what}: URLs with credentials are refused` };
  return { url };
}

// A small integer from a parameter, if it is one of `allowed`; otherwise null.
export function intParam(value, allowed) {
  if (value === null || value === undefined || !/^\d{1,2}$/.test(value)) return null;
  const n = Number(value);
  return allowed.includes(n) ? n : null;
}

// A file name to show: the URL's last path segment, printable characters only, at most 80.
export function fileNameOf(url) {
  let name = '';
  try { name = decodeURIComponent(url.pathname.split('/').pop() || ''); } catch { name = url.pathname.split('/').pop() || ''; }
  name = name.replace(/[^\w.\- ]/g, '_').slice(0, 80);
  return name || 'mesh.obj';
}
