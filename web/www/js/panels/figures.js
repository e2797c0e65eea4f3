// Phase and safety figures of the current run: time in each executive state,
// closest human-robot distance, protective stops and warnings.
export class FiguresPanel {
  constructor(root) { this.root = root; this.reset(); }

  reset() {
    this.phase = null; this.phaseStart = 0; this.durations = {}; this.minDistance = Infinity;
    this.stops = 0; this.warnings = 0; this.switches = 0; this.lastStamp = 0;
    this.render();
  }

  attention(a) {
    const t = a.stamp_ns / 1e9;
    if (this.phase !== a.state) {
      if (this.phase !== null) this.switches++;
      this.phase = a.state; this.phaseStart = t;
    }
    if (this.lastStamp) this.durations[a.state] = (this.durations[a.state] ?? 0) + Math.max(0, t - this.lastStamp);
    this.lastStamp = t;
    const now = performance.now();
    if (now - (this.lastRender ?? 0) > 250) { this.lastRender = now; this.render(); }
  }

  facts(f) {
    for (const h of f.humans ?? []) if (h.tracked) this.minDistance = Math.min(this.minDistance, h.distance_human_robot);
  }

  event(e) {
    if (e.kind === 'stop') this.stops++;
    if (e.level !== 'Info') this.warnings++;
  }

  render() {
    const phases = Object.entries(this.durations).map(([k, v]) => `${k} ${v.toFixed(1)} s`).join(' · ') || '—';
    const d = Number.isFinite(this.minDistance) ? `${this.minDistance.toFixed(2)} m` : '—';
    this.root.innerHTML = `<table class="kv">
      <tr><td>phase</td><td data-testid="fig-phase">${this.phase ?? '—'} (${(this.lastStamp - this.phaseStart).toFixed(1)} s)</td></tr>
      <tr><td>time per phase</td><td>${phases}</td></tr>
      <tr><td>task switches</td><td>${this.switches}</td></tr>
      <tr><td>closest human–robot</td><td data-testid="fig-min-distance">${d}</td></tr>
      <tr><td>protective stops / warnings</td><td>${this.stops} / ${this.warnings}</td></tr></table>`;
  }
}
