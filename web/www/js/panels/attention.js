// The attention panel: one live timeline per behaviour in the style of the paper's
// Fig. 6 — activations of the perceptual schema as bars (height = the period then),
// releases of the motor schema as red circles, and the period p_b as a line.
// Fed by the frame's `ticks` (every attention tick, see protocol.md).
import uPlot from 'uplot';

const WINDOW_S = 10;
const RELEASE_EVERY = 10;  // draw a circle every few ticks while released, and at onset

export class AttentionPanel {
  constructor(root, debug) {
    this.root = root;
    this.debug = debug;
    this.names = [];
    this.rows = [];
    this.dirty = false;
    this.lastRedraw = 0;
    this.latestState = null;
    const loop = (now) => {
      if (this.dirty && now - this.lastRedraw > 100) this.redraw(now);
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  setBehaviours(names) {
    if (this.names.length) return;
    this.names = names;
    const width = Math.max(300, this.root.clientWidth - 4);
    for (let b = 0; b < names.length; ++b) {
      const div = document.createElement('div');
      div.className = 'behaviour';
      div.dataset.testid = `timeline-${names[b]}`;
      const label = document.createElement('div');
      label.className = 'name';
      label.textContent = names[b];
      const plotDiv = document.createElement('div');
      div.append(label, plotDiv);
      this.root.append(div);
      const data = { t: [], period: [], act: [], rel: [], prevReleased: false, count: 0 };
      const opts = {
        width: width - 74, height: 72, legend: { show: false }, cursor: { show: false },
        scales: { x: { time: false }, y: { range: [0, 12] } },
        axes: [{ stroke: '#8a919c', size: 22, font: '10px sans-serif', grid: { stroke: '#2a3039' } },
               { stroke: '#8a919c', size: 30, font: '10px sans-serif', grid: { stroke: '#2a3039' }, splits: () => [0, 5, 10] }],
        series: [
          {},
          { label: 'period', stroke: '#f0a030', width: 1.5, points: { show: false } },
          { label: 'activation', stroke: '#6aa8ff', fill: '#6aa8ff', width: 1,
            paths: uPlot.paths.bars({ size: [1, 2], align: 0 }), points: { show: false } },
          { label: 'release', stroke: '#e0524a', paths: () => null,
            points: { show: true, size: 5, stroke: '#e0524a', fill: '#e0524a' } },
        ],
      };
      const plot = new uPlot(opts, [[], [], [], []], plotDiv);
      this.rows.push({ div, label, plot, data });
    }
  }

  clear() {
    for (const r of this.rows) Object.assign(r.data, { t: [], period: [], act: [], rel: [], prevReleased: false });
    this.dirty = true;
  }

  setState(a) {
    this.latestState = a;
    a.behaviours.forEach((b, i) => {
      const row = this.rows[i];
      if (row) row.label.className = 'name' + (b.released ? ' released' : '');
    });
  }

  // ticks: [tick, stamp_ns, activated_mask, released_mask, periods[7], alpha, alpha_s, state]
  addTicks(ticks) {
    for (const [tick, stamp, act, rel, periods] of ticks) {
      const t = stamp / 1e9;
      this.rows.forEach((row, b) => {
        const d = row.data;
        const p = periods[b];
        const released = (rel >> b) & 1;
        d.t.push(t);
        d.period.push(p);
        d.act.push((act >> b) & 1 ? p : null);
        d.rel.push(released && (!d.prevReleased || tick % RELEASE_EVERY === 0) ? 0.6 : null);
        d.prevReleased = !!released;
        d.count++;
      });
    }
    this.dirty = true;
  }

  redraw(now) {
    this.lastRedraw = now;
    this.dirty = false;
    for (const row of this.rows) {
      const d = row.data;
      if (!d.t.length) { row.plot.setData([[], [], [], []]); continue; }
      const end = d.t[d.t.length - 1];
      let cut = 0;
      while (cut < d.t.length && d.t[cut] < end - WINDOW_S) cut++;
      if (cut > 0) for (const k of ['t', 'period', 'act', 'rel']) d[k].splice(0, cut);
      const maxP = Math.max(12, ...d.period);
      row.plot.setScale('y', { min: 0, max: maxP });
      row.plot.setData([d.t, d.period, d.act, d.rel], false);
      row.plot.setScale('x', { min: Math.max(0, end - WINDOW_S), max: Math.max(end, WINDOW_S) });
    }
    this.debug.redraws = (this.debug.redraws ?? 0) + 1;
  }

  // For tests: the number of points in each timeline and the activations/releases drawn.
  summary() {
    return this.rows.map((r) => ({
      points: r.data.t.length,
      activations: r.data.act.filter((x) => x !== null).length,
      releases: r.data.rel.filter((x) => x !== null).length,
      lastTime: r.data.t[r.data.t.length - 1] ?? null,
    }));
  }
}
