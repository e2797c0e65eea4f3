// Controls: scenario choice and start/pause/reset, speed of real time, event
// injection, live parameter editing, recording. Every request carries the token
// (from the page's #token=… or typed in); the server's reply is shown as it comes.
export class ControlsPanel {
  constructor(root, connection) {
    this.connection = connection;
    const token = new URLSearchParams(location.hash.slice(1)).get('token') ?? sessionStorage.getItem('heed-token') ?? '';
    root.innerHTML = `
      <div class="controls-row"><label>token <input id="token" data-testid="token" size="20" type="password"></label></div>
      <div class="controls-row">
        <select id="scenario" data-testid="scenario"></select>
        <button data-cmd="Load" data-testid="btn-load">Load</button>
        <button data-cmd="Start" data-testid="btn-start">Start</button>
        <button data-cmd="Pause" data-testid="btn-pause">Pause</button>
        <button data-cmd="Resume" data-testid="btn-resume">Resume</button>
        <button data-cmd="Reset" data-testid="btn-reset">Reset</button>
        <button data-cmd="Stop" data-testid="btn-stop">Stop</button>
      </div>
      <div class="controls-row">
        <label>speed <input id="speed" data-testid="speed" size="4" value="1.0"></label>
        <button id="set-speed" data-testid="btn-speed">Set speed</button>
        <button id="record-start" data-testid="btn-record-start">Record</button>
        <button id="record-stop" data-testid="btn-record-stop">Stop recording</button>
      </div>
      <div class="controls-row">
        <select id="event-kind" data-testid="event-kind"></select>
        <input id="event-human" data-testid="event-human" size="6" placeholder="human">
        <button id="inject" data-testid="btn-inject">Inject event</button>
      </div>
      <div class="controls-row">
        <select id="param" data-testid="param"></select>
        <input id="param-value" data-testid="param-value" size="8">
        <button id="set-param" data-testid="btn-param">Set</button>
      </div>
      <div id="param-doc" class="muted"></div>
      <div>reply: <span id="reply" data-testid="reply">—</span></div>
      <div>last command result: <span id="result" data-testid="command-result">—</span></div>`;
    const $ = (id) => root.querySelector('#' + id);
    this.$ = $;
    $('token').value = token;
    $('token').addEventListener('change', () => sessionStorage.setItem('heed-token', $('token').value));
    root.querySelectorAll('button[data-cmd]').forEach((b) =>
      b.addEventListener('click', () => {
        const cmd = b.dataset.cmd;
        this.send({ type: 'command', command: cmd, argument: cmd === 'Load' ? $('scenario').value : '' });
      }));
    $('set-speed').addEventListener('click', () => this.send({ type: 'command', command: 'SetSpeed', argument: $('speed').value }));
    $('inject').addEventListener('click', () => {
      const ev = { kind: $('event-kind').value };
      if ($('event-human').value) ev.human = $('event-human').value;
      this.send({ type: 'command', command: 'InjectEvent', argument: JSON.stringify(ev) });
    });
    $('set-param').addEventListener('click', () =>
      this.send({ type: 'command', command: 'SetParameter', argument: `${$('param').value}=${$('param-value').value}` }));
    $('param').addEventListener('change', () => this.showParam());
    $('record-start').addEventListener('click', () => this.send({ type: 'record', action: 'start' }));
    $('record-stop').addEventListener('click', () => this.send({ type: 'record', action: 'stop' }));
  }

  setInfo(info) {
    const fill = (sel, items) => { sel.innerHTML = ''; for (const v of items) sel.add(new Option(v, v)); };
    fill(this.$('scenario'), info.scenarios?.length ? info.scenarios : ['(none found)']);
    fill(this.$('event-kind'), info.event_kinds ?? []);
    this.params = info.parameters ?? [];
    fill(this.$('param'), this.params.map((p) => p.key));
    this.showParam();
  }

  showParam() {
    const p = this.params?.find((x) => x.key === this.$('param').value);
    if (!p) return;
    this.$('param-value').value = JSON.stringify(p.value);
    this.$('param-doc').textContent = `${p.doc} [${p.min}, ${p.max}] ${p.unit}`;
  }

  async send(body) {
    const reply = await this.connection.request({ ...body, token: this.$('token').value });
    const el = this.$('reply');
    el.textContent = reply.ok ? `accepted (command ${reply.command_id})` : `refused: ${reply.reason}`;
    el.className = reply.ok ? 'ok' : 'bad';
    window.heed.lastReply = reply;
    return reply;
  }

  status(s) {
    if (!s.last_command_id) return;
    this.$('result').textContent = `command ${s.last_command_id}: ${s.last_command_result || 'ok'}`;
  }
}
