// Colour maps for points: height or intensity through a perceptual rainbow (Google's Turbo, the published
// polynomial fit), with the range taken from the data's 2nd and 98th percentiles so outliers do not wash it out.

export function turbo(t, out, o) {
  const x = Math.min(1, Math.max(0, t));
  const x2 = x * x, x3 = x2 * x, x4 = x3 * x, x5 = x4 * x;
  out[o] = clamp01(0.13572138 + 4.6153926 * x - 42.66032258 * x2 + 132.13108234 * x3 - 152.94239396 * x4 + 59.28637943 * x5);
  out[o + 1] = clamp01(0.09140261 + 2.19418839 * x + 4.84296658 * x2 - 14.18503333 * x3 + 4.27729857 * x4 + 2.82956604 * x5);
  out[o + 2] = clamp01(0.1066733 + 12.64194608 * x - 60.58204836 * x2 + 110.36276771 * x3 - 89.90310912 * x4 + 27.34824973 * x5);
}

const clamp01 = (v) => Math.min(1, Math.max(0, v));

// The [lo, hi] range holding the middle 96 % of `values` (every `stride`-th from `offset`).
export function robustRange(values, stride = 1, offset = 0) {
  const n = Math.floor((values.length - offset + stride - 1) / stride);
  if (n <= 0) return [0, 1];
  const step = Math.max(1, Math.floor(n / 20000));  // a sample is enough for percentiles
  const sample = [];
  for (let i = 0; i < n; i += step) sample.push(values[offset + i * stride]);
  sample.sort((a, b) => a - b);
  const lo = sample[Math.floor(0.02 * (sample.length - 1))];
  const hi = sample[Math.floor(0.98 * (sample.length - 1))];
  return hi > lo ? [lo, hi] : [lo, lo + 1];
}

// Fills `colours` (RGB floats) for a cloud's points by height (z) or intensity over `range`.
export function colourPoints(positions, intensity, mode, range, colours) {
  const n = positions.length / 3;
  const [lo, hi] = range;
  const scale = 1 / (hi - lo);
  for (let i = 0; i < n; ++i) {
    const v = mode === 'intensity' && intensity ? intensity[i] : positions[3 * i + 2];
    turbo(0.08 + 0.92 * (v - lo) * scale, colours, 3 * i);  // Turbo's darkest end would vanish on the background
  }
}
