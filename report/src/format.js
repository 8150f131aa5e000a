// Number formatting shared by the tables and the plots. Tables show up to 10
// significant digits so that what a reader copies is the value to ~1e-10.

export function formatNumber(x) {
  if (x === null || x === undefined) return 'NaN';
  if (typeof x !== 'number') return String(x);
  if (Number.isNaN(x)) return 'NaN';
  if (!Number.isFinite(x)) return x > 0 ? 'inf' : '-inf';
  if (Number.isInteger(x) && Math.abs(x) < 1e15) return String(x);
  const s = String(Number(x.toPrecision(10)));
  return s;
}

/** Parses back what formatNumber wrote. */
export function parseNumber(s) {
  const t = s.trim();
  if (t === 'NaN') return NaN;
  if (t === 'inf') return Infinity;
  if (t === '-inf') return -Infinity;
  return Number(t);
}

export function formatValue(v) {
  if (typeof v === 'number' || v === null) return formatNumber(v);
  if (typeof v === 'boolean') return v ? 'true' : 'false';
  if (typeof v === 'string') return v;
  return JSON.stringify(v);
}

const kUnits = [
  ['_n_per_m', 'N/m'], ['_nm', 'N·m'], ['_m_per_s', 'm/s'], ['_rad_per_s', 'rad/s'],
  ['_n', 'N'], ['_m', 'm'], ['_rad', 'rad'], ['_s', 's'], ['_j', 'J'], ['_kg', 'kg'],
  ['_hz', 'Hz'], ['_deg', 'deg'],
];

/** Splits a column or metric name into a label and a unit from its suffix. */
export function unitOf(name) {
  for (const [suffix, unit] of kUnits) {
    if (name.endsWith(suffix) && name.length > suffix.length) {
      return { label: name.slice(0, -suffix.length), unit };
    }
  }
  return { label: name, unit: '' };
}

export function statusClass(status) {
  const s = String(status ?? '');
  if (s === 'ok') return 'ok';
  if (s.startsWith('diverged')) return 'diverged';
  if (s.startsWith('failed')) return 'failed';
  return 'unknown';
}
