// Mean and two-sided 95 % Student-t interval over seeds.

// t_{0.975, df} for df = 1..30.
const kT975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
  2.201, 2.179, 2.16, 2.145, 2.131, 2.12, 2.11, 2.101, 2.093, 2.086,
  2.08, 2.074, 2.069, 2.064, 2.06, 2.056, 2.052, 2.048, 2.045, 2.042];

export function tQuantile975(df) {
  if (df <= 30) return kT975[df - 1];
  // Past 30, interpolate in 1/df towards the normal quantile (error < 1e-3).
  const anchors = [[30, 2.042], [40, 2.021], [60, 2.0], [120, 1.98], [Infinity, 1.96]];
  for (let i = 0; i + 1 < anchors.length; ++i) {
    const [d0, t0] = anchors[i];
    const [d1, t1] = anchors[i + 1];
    if (df <= d1) {
      const u = (1 / d0 - 1 / df) / (1 / d0 - (d1 === Infinity ? 0 : 1 / d1));
      return t0 + u * (t1 - t0);
    }
  }
  return 1.96;
}

/** {n, mean, half} of the finite values; half is the 95 % half-width (0 when n < 2). */
export function meanInterval(values) {
  const xs = values.filter((v) => typeof v === 'number' && Number.isFinite(v));
  const n = xs.length;
  if (n === 0) return { n: 0, mean: NaN, half: NaN };
  const mean = xs.reduce((a, b) => a + b, 0) / n;
  if (n < 2) return { n, mean, half: 0 };
  const variance = xs.reduce((a, b) => a + (b - mean) ** 2, 0) / (n - 1);
  return { n, mean, half: tQuantile975(n - 1) * Math.sqrt(variance / n) };
}
