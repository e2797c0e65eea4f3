// The executive panel: state, task triple, why it switched, α, α_s, τ and progress.
const fmt = (x, n = 2) => (typeof x === 'number' ? x.toFixed(n) : '—');
const clamp01 = (v) => Math.max(0, Math.min(1, v));

export class ExecutivePanel {
  constructor(root) {
    this.root = root;
    this.lastReason = '';
    root.innerHTML = `<table class="kv">
      <tr><td>state</td><td data-testid="exec-state" id="exec-state">—</td></tr>
      <tr><td>task (state, human, object)</td><td data-testid="exec-task" id="exec-task">—</td></tr>
      <tr><td>why it switched</td><td data-testid="exec-reason" id="exec-reason">—</td></tr>
      <tr><td>α (allowed)</td><td><span data-testid="exec-alpha" id="exec-alpha">—</span><div class="bar"><div id="exec-alpha-bar"></div></div></td></tr>
      <tr><td>α<sub>s</sub> (executor)</td><td><span data-testid="exec-alpha-s" id="exec-alpha-s">—</span><div class="bar"><div id="exec-alpha-s-bar"></div></div></td></tr>
      <tr><td>τ / progress</td><td><span data-testid="exec-tau" id="exec-tau">—</span><div class="bar"><div id="exec-progress-bar"></div></div></td></tr>
      <tr><td>tick</td><td data-testid="exec-tick" id="exec-tick">—</td></tr>
    </table>`;
    this.el = (id) => root.querySelector('#' + id);
  }

  update(a) {
    this.el('exec-state').textContent = a.state + (a.fixed_rate ? ' (fixed rate)' : '');
    this.el('exec-task').textContent = `(${a.state}, ${a.task_human || '—'}, ${a.task_object || '—'})`;
    // last_switch (added by the web process) survives frames dropped between ticks.
    if (a.switch_reason) this.lastReason = a.switch_reason;
    else if (a.last_switch?.reason) this.lastReason = a.last_switch.reason;
    this.el('exec-reason').textContent = this.lastReason || '—';
    this.el('exec-alpha').textContent = fmt(a.alpha);
    this.el('exec-alpha-bar').style.width = `${100 * clamp01(a.alpha)}%`;
    this.el('exec-alpha-s').textContent = fmt(a.alpha_s);
    this.el('exec-alpha-s-bar').style.width = `${100 * clamp01(a.alpha_s)}%`;
    this.el('exec-tau').textContent = `${fmt(a.tau)} s · ${fmt(100 * a.progress, 0)} %`;
    this.el('exec-progress-bar').style.width = `${100 * clamp01(a.progress)}%`;
    this.el('exec-tick').textContent = String(a.tick);
  }
}
