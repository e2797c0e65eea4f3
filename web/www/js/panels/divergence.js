// Side-by-side runs: the mirror twin's divergence (TwinDivergence, one per 100 ms
// prediction window) as a live plot — the largest joint error (mrad), the end-effector
// error (mm) and the separation prediction error |predicted − actual| (mm) over the
// last WINDOW_S seconds. The block stays hidden until the first divergence arrives
// (no mirror twin running: nothing is shown).
import uPlot from 'uplot';

const WINDOW_S = 20;

export class DivergencePanel {
  constructor(block, root, debug) {
    this.block = block;
    this.root = root;
    this.debug = debug;
    this.plot = null;
    this.data = { t: [], joint: [], ee: [], sep: [] };
    this.dirty = false;
    this.lastRedraw = 0;
    debug.divergences = 0;
    const loop = (now) => {
      if (this.dirty && this.plot && now - this.lastRedraw > 200) {
        this.lastRedraw = now;
        this.dirty = false;
        const d = this.data;
        this.plot.setData([d.t, d.joint, d.ee, d.sep]);
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  ensurePlot() {
    if (this.plot) return;
    this.block.classList.remove('hidden');
    const width = Math.max(280, this.root.clientWidth - 4);
    const opts = {
      width, height: 140, cursor: { show: false },
      legend: { show: true, live: false },
      scales: { x: { time: false }, y: { range: (u, min, max) => [0, Math.max(1, max * 1.1)] } },
      axes: [{ stroke: '#8a919c', size: 22, font: '10px sans-serif', grid: { stroke: '#2a3039' } },
             { stroke: '#8a919c', size: 36, font: '10px sans-serif', grid: { stroke: '#2a3039' } }],
      series: [
        { label: 't (s)' },
        { label: 'joint (mrad)', stroke: '#6aa8ff', width: 1.5, points: { show: false } },
        { label: 'EE (mm)', stroke: '#f0a030', width: 1.5, points: { show: false } },
        { label: 'separation (mm)', stroke: '#e0524a', width: 1.5, points: { show: false }, spanGaps: false },
      ],
    };
    this.plot = new uPlot(opts, [[], [], [], []], this.root);
  }

  add(d) {
    this.ensurePlot();
    this.debug.divergences++;
    this.debug.lastDivergence = d;
    const t = d.stamp_ns / 1e9;
    const x = this.data;
    if (x.t.length && t < x.t[x.t.length - 1]) this.reset();
    const sepKnown = d.predicted_min_separation >= 0 && d.actual_min_separation >= 0;
    x.t.push(t);
    x.joint.push(d.max_joint_error * 1e3);
    x.ee.push(d.end_effector_error * 1e3);
    x.sep.push(sepKnown ? Math.abs(d.predicted_min_separation - d.actual_min_separation) * 1e3 : null);
    while (x.t.length && x.t[0] < t - WINDOW_S) for (const k of Object.keys(x)) x[k].shift();
    this.dirty = true;
  }

  reset() {
    this.data = { t: [], joint: [], ee: [], sep: [] };
    this.dirty = true;
  }
}
