// Writes a realistic sample DATA blob for the run viewer, so that the page and its
// browser test can be developed without the C++ side.
// Usage: node report/dev/sample_data.mjs OUT.json [--no-recording] [--compare | --bench] [--rows N]
// The scene: two three-link arms carry a box between them over a soft carpet, a
// small mesh wedge lies on the ground; the trace is sampled at 500 Hz for 6 s.
import { writeFileSync } from 'node:fs';

const args = process.argv.slice(2);
const outFile = args.find((a) => !a.startsWith('--') && !/^\d+$/.test(a));
if (!outFile) {
  console.error('usage: node report/dev/sample_data.mjs OUT.json [--no-recording] [--compare | --bench] [--rows N]');
  process.exit(2);
}
const withRecording = !args.includes('--no-recording');
const compare = args.includes('--compare');
const bench = args.includes('--bench');
const rowsIdx = args.indexOf('--rows');
const traceRows = rowsIdx >= 0 ? Number(args[rowsIdx + 1]) : 3000;

// Deterministic pseudo-random numbers (mulberry32), so the sample is the same every time.
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// Quaternions as [x, y, z, w].
const qAxis = (ax, ay, az, angle) => {
  const s = Math.sin(angle / 2);
  return [ax * s, ay * s, az * s, Math.cos(angle / 2)];
};
const qMul = (a, b) => [
  a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
  a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
  a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
  a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
];
const qRot = (q, v) => {
  const p = qMul(qMul(q, [v[0], v[1], v[2], 0]), [-q[0], -q[1], -q[2], q[3]]);
  return [p[0], p[1], p[2]];
};
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const round = (x, digits = 6) => Number(x.toFixed(digits));
const pose = (p, q) => [...p, ...q].map((x) => round(x, 7));

const duration_s = 6.0;
const identity = [0, 0, 0, 1];

// Arm of three links: a vertical base cylinder, a shoulder box and a forearm cylinder.
// Joint 1 turns about z at the base, joints 2 and 3 pitch about the link's y axis.
function armLinks(prefix, p_WBase, yaw, q) {
  const q_WB = qAxis(0, 0, 1, yaw + q[0]);
  const base = { p: add(p_WBase, [0, 0, 0.15]), q: q_WB };
  const q_W1 = qMul(q_WB, qAxis(0, 1, 0, q[1]));
  const p_W1 = add(p_WBase, [0, 0, 0.3]);
  const link1 = { p: add(p_W1, qRot(q_W1, [0, 0, 0.2])), q: q_W1 };
  const q_W2 = qMul(q_W1, qAxis(0, 1, 0, q[2]));
  const p_W2 = add(p_W1, qRot(q_W1, [0, 0, 0.4]));
  const link2 = { p: add(p_W2, qRot(q_W2, [0, 0, 0.175])), q: q_W2 };
  const tcp = add(p_W2, qRot(q_W2, [0, 0, 0.35]));
  return {
    objects: [
      { name: `${prefix}/link_0`, kind: 'link',
        shapes: [{ type: 'cylinder', radius: 0.07, length: 0.3, pose: pose([0, 0, 0], identity) }] },
      { name: `${prefix}/link_1`, kind: 'link',
        shapes: [{ type: 'box', size: [0.09, 0.09, 0.4], pose: pose([0, 0, 0], identity) },
                 { type: 'sphere', radius: 0.06, pose: pose([0, 0, -0.2], identity) }] },
      { name: `${prefix}/link_2`, kind: 'link',
        shapes: [{ type: 'cylinder', radius: 0.035, length: 0.35, pose: pose([0, 0, 0], identity) }] },
    ],
    poses: [base, link1, link2],
    tcp,
  };
}

function jointAngles(t, phase) {
  const w = (2 * Math.PI) / 3.0;
  // A slow lift on top of the periodic motion, so that the box ends higher than it starts.
  return [0.15 * Math.sin(w * t + phase), 0.9 + 0.15 * Math.sin(w * t) - 0.03 * t, 0.9 - 0.25 * Math.sin(w * t)];
}

function scene(t) {
  const left = armLinks('left', [0, -0.55, 0], Math.PI / 2, jointAngles(t, 0));
  const right = armLinks('right', [0, 0.55, 0], -Math.PI / 2, jointAngles(t, Math.PI));
  const boxCentre = [0.5 * (left.tcp[0] + right.tcp[0]), 0, 0.5 * (left.tcp[2] + right.tcp[2])];
  const boxQ = qAxis(0, 0, 1, 0.1 * Math.sin(t));
  return { left, right, boxCentre, boxQ };
}

function makeRecording() {
  const rate_hz = 50;
  const frames = Math.round(duration_s * rate_hz) + 1;
  const s0 = scene(0);
  const objects = [
    { name: 'ground', kind: 'ground', shapes: [{ type: 'plane', pose: pose([0, 0, 0], identity) }] },
    ...s0.left.objects,
    ...s0.right.objects,
    { name: 'box', kind: 'body',
      shapes: [{ type: 'box', size: [0.3, 0.08, 0.2], pose: pose([0, 0, 0], identity) }] },
    { name: 'wedge', kind: 'body',
      shapes: [{ type: 'mesh',
                 vertices: [0, 0, 0, 0.2, 0, 0, 0, 0.15, 0, 0, 0, 0.1, 0.2, 0, 0.1, 0, 0.15, 0.1],
                 triangles: [0, 2, 1, 3, 4, 5, 0, 1, 4, 0, 4, 3, 0, 3, 5, 0, 5, 2, 1, 2, 5, 1, 5, 4],
                 pose: pose([-0.1, -0.075, 0], identity) }] },
  ];
  const nx = 4, ny = 3;
  const carpetTriangles = [];
  for (let j = 0; j + 1 < ny; ++j) {
    for (let i = 0; i + 1 < nx; ++i) {
      const a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      carpetTriangles.push(a, b, d, a, d, c);
    }
  }
  const time_s = [], poses = [], soft = [], contacts = [];
  for (let f = 0; f < frames; ++f) {
    const t = f / rate_hz;
    const s = scene(t);
    const row = [];
    row.push(...pose([0, 0, 0], identity));
    for (const l of [...s.left.poses, ...s.right.poses]) row.push(...pose(l.p, l.q));
    row.push(...pose(s.boxCentre, s.boxQ));
    row.push(...pose([0.8, 0.6, 0], qAxis(0, 0, 1, 0.6)));
    const nodes = [];
    for (let j = 0; j < ny; ++j) {
      for (let i = 0; i < nx; ++i) {
        const x = 0.45 + 0.2 * i, y = -0.2 + 0.2 * j;
        nodes.push(round(x), round(y), round(0.01 + 0.03 * Math.sin(2 * t + i + 0.5 * j) ** 2));
      }
    }
    const squeeze_n = 20 + 6 * Math.sin((2 * Math.PI * t) / 3);
    const weight_n = 0.5 * 2.0 * 9.81;
    contacts.push([
      // The box's push on each gripper: outwards, and its weight down.
      [...s.left.tcp.map((x) => round(x)), 0, round(-squeeze_n), round(-weight_n)],
      [...s.right.tcp.map((x) => round(x)), 0, round(squeeze_n), round(-weight_n)],
      [0.8, 0.6, 0, 0, 0, round(0.3 * 9.81)],
    ]);
    time_s.push(round(t));
    poses.push(row);
    soft.push([nodes]);
  }
  return {
    format: 'tandem-recording', version: 1, rate_hz,
    objects,
    soft_bodies: [{ name: 'carpet', nodes: nx * ny, triangles: carpetTriangles }],
    frames: { time_s, poses, soft, contacts },
    events: [
      { time_s: 0.5, text: 'grasp left box' },
      { time_s: 0.52, text: 'grasp right box' },
      { time_s: 3.0, text: 'cycle 1 done' },
      { time_s: 5.5, text: 'release box' },
    ],
  };
}

function makeTrace(rows, gain, seed) {
  const r = rng(seed);
  const columns = ['time_s', 'left_tcp_z_m', 'left_tcp_z_desired_m', 'right_tcp_z_m',
    'right_tcp_z_desired_m', 'left_force_z_n', 'right_force_z_n', 'coupling_force_n',
    'left_q2_rad', 'right_q2_rad', 'phase'];
  const data = columns.map(() => []);
  for (let i = 0; i < rows; ++i) {
    const t = (i * duration_s) / rows;
    const s = scene(t);
    const desired = 0.5 + 0.1 * Math.sin((2 * Math.PI * t) / 3);
    const err = gain * 0.02 * Math.exp(-t / 2) * Math.sin(9 * t);
    const noise = () => (r() - 0.5) * 0.002;
    const values = [
      round(t, 6), round(s.left.tcp[2] + err + noise(), 7), round(desired, 7),
      round(s.right.tcp[2] - err + noise(), 7), round(desired, 7),
      round(9.81 + 5 * err * 100 + noise() * 200, 5), round(9.81 - 5 * err * 100 + noise() * 200, 5),
      round(20 + 6 * Math.sin((2 * Math.PI * t) / 3) + noise() * 100, 5),
      round(jointAngles(t, 0)[1], 7), round(jointAngles(t, Math.PI)[1], 7),
      round(((2 * Math.PI * t) / 3) % (2 * Math.PI), 7),
    ];
    values.forEach((v, c) => data[c].push(v));
  }
  // A sensor dropout: the engine writes NaN, which the report carries as null.
  for (let i = Math.floor(rows * 0.4); i < Math.floor(rows * 0.4) + 20 && i < rows; ++i) {
    data[7][i] = null;
  }
  return { columns, rows, every: 1, data };
}

function makeMetrics(controller, seed, gain) {
  const r = rng(seed * 97 + controller.length);
  const cycles = [];
  for (let c = 0; c < 10; ++c) {
    const decay = Math.exp(-c * 0.35 * (controller === 'coupled' ? 1.6 : 1));
    cycles.push({
      rms_tracking_error_m: 0.012 * gain * decay + 0.0004 + 0.0002 * r(),
      peak_coupling_force_n: 24 + 10 * gain * decay + r(),
      internal_force_rms_n: 3.1 * gain * decay + 0.4 * r(),
    });
  }
  const last = cycles[cycles.length - 1];
  return {
    task: 'lwr-pair', controller, seed,
    status: seed === 3 && controller === 'fb' ? 'diverged: coupling force 412.5 N > 400 N' : 'ok',
    plant: 'bullet',
    params: {
      'dmp.kernels': 25, 'dmp.alpha_z': 48.0, 'coupling.stiffness_n_per_m': 800.0,
      'coupling.latency_s': 0.004, 'rc.epsilon': 0.35, 'impedance.stiffness_n_per_m': 1500,
      'scenario.robot': 'robots/lwr/lwr.urdf', 'predict_latency': true,
    },
    metrics: {
      rms_tracking_error_m: last.rms_tracking_error_m,
      final_error_m: last.rms_tracking_error_m * 0.73123456789,
      peak_coupling_force_n: Math.max(...cycles.map((c) => c.peak_coupling_force_n)),
      internal_force_rms_n: last.internal_force_rms_n,
      box_drop_m: 0,
      improvement_ratio: cycles[0].rms_tracking_error_m / last.rms_tracking_error_m,
      cycles_to_converge: controller === 'coupled' ? 4 : 7,
      energy_j: 1234567.890123,
      tiny_value: 1.234567890123e-12,
    },
    cycles,
    timing: { sim_time_s: duration_s, wall_time_s: 2.3417 * gain, control_ticks: 6000, physics_steps: 24000 },
    build: { version: '0.4.0', git: 'adf4a66', compiler: 'GCC 12.2.0', build_type: 'Release', bullet: '3.24' },
  };
}

// bench.json's summary entry of some samples: mean, sd and the 95 % Student-t interval.
function summaryEntry(values) {
  const t975 = [NaN, 12.706, 4.303, 3.182, 2.776];
  const n = values.length;
  const mean = values.reduce((a, b) => a + b, 0) / n;
  const sd = n > 1 ? Math.sqrt(values.reduce((a, b) => a + (b - mean) ** 2, 0) / (n - 1)) : null;
  const half = n > 1 ? t975[n - 1] * sd / Math.sqrt(n) : null;
  return { mean, stddev: sd, ci95: n > 1 ? [mean - half, mean + half] : [null, null], count: n };
}

let data;
if (bench) {
  // Two tasks' worth of a bench: lwr-pair (fb, coupled; 3 seeds) with two claims, one failed.
  const controllers = ['fb', 'coupled'];
  const seeds = [1, 2, 3];
  const runs = [];
  const benchRuns = [];
  for (const controller of controllers) {
    for (const seed of seeds) {
      const m = makeMetrics(controller, seed, (controller === 'fb' ? 1.8 : 1.0) * (1 + 0.05 * seed));
      runs.push({ task: 'lwr-pair', controller, seed, cycles: m.cycles, recording: seed === 1 });
      benchRuns.push({ controller, seed, status: m.status, metrics: m.metrics,
        timing: { real_time_factor: 2.6 / m.timing.wall_time_s, physics_share: 0.8 } });
    }
  }
  const summary = {};
  const timing = {};
  for (const c of controllers) {
    const own = benchRuns.filter((r) => r.controller === c);
    summary[c] = {};
    for (const name of Object.keys(own[0].metrics)) {
      summary[c][name] = { ...summaryEntry(own.map((r) => r.metrics[name])), direction: 'lower' };
    }
    timing[c] = { real_time_factor: summaryEntry(own.map((r) => r.timing.real_time_factor)),
      physics_share: summaryEntry(own.map((r) => r.timing.physics_share)) };
  }
  const claims = [
    { claim: 'coupled.rms_tracking_error_m < fb.rms_tracking_error_m', why: 'P2 eq 10', holds: true,
      reason: '', lhs: summary.coupled.rms_tracking_error_m, bound: summary.fb.rms_tracking_error_m.mean },
    { claim: 'coupled.cycles_to_converge <= 3', why: 'an example that fails', holds: false,
      reason: 'mean 4, bound 3', lhs: summary.coupled.cycles_to_converge, bound: 3 },
  ];
  data = {
    kind: 'bench',
    title: 'bench: lwr-pair',
    bench: {
      bench: {
        quick: false, jobs: 2, build: { version: '0.4.0', git: 'adf4a66', compiler: 'GNU 12.2.0', bullet: '3.24' },
        wall_time_s: 14.2,
        tasks: [{ task: 'lwr-pair', controllers, seeds: seeds.length, overrides: [], claims_file: 'lwr-pair.toml',
          params: {}, runs: benchRuns, summary, timing, claims }],
        claims: { checked: 2, failed: 1, failures: ['lwr-pair: coupled.cycles_to_converge <= 3 (mean 4, bound 3)'] },
      },
      runs,
    },
  };
} else if (!compare) {
  const metrics = makeMetrics('coupled', 1, 1.0);
  data = {
    kind: 'run',
    title: 'lwr-pair coupled seed 1',
    run: { metrics, trace: makeTrace(traceRows, 1.0, 1), recording: withRecording ? makeRecording() : null },
  };
} else {
  const controllers = ['fb', 'coupled'];
  const seeds = [1, 2, 3];
  const runs = [];
  for (const controller of controllers) {
    for (const seed of seeds) {
      const gain = controller === 'fb' ? 1.8 : 1.0;
      const metrics = makeMetrics(controller, seed, gain * (1 + 0.05 * seed));
      runs.push({ controller, seed, metrics, trace: seed === 1 ? makeTrace(Math.min(traceRows, 1500), gain, seed) : null });
    }
  }
  data = {
    kind: 'compare',
    title: 'lwr-pair: fb vs coupled',
    compare: {
      compare: {
        task: 'lwr-pair', controllers, seeds,
        runs: runs.map((r) => ({ controller: r.controller, seed: r.seed, status: r.metrics.status,
                                 metrics: r.metrics.metrics, dir: `runs/${r.controller}-seed${r.seed}` })),
      },
      runs,
    },
  };
}
writeFileSync(outFile, JSON.stringify(data));
console.log(`${outFile}: ${data.kind}`);
