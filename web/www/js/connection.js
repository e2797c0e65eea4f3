// The dashboard's WebSocket connection (protocol heed.dashboard.v1, see
// /protocol.md): reconnects, parses messages and hands each to its listeners.
export class Connection {
  constructor(url) {
    this.url = url;
    this.listeners = new Map();
    this.nextId = 1;
    this.pending = new Map();
    this.open = false;
    this.connect();
  }

  on(type, fn) {
    if (!this.listeners.has(type)) this.listeners.set(type, []);
    this.listeners.get(type).push(fn);
  }

  emit(type, value) {
    for (const fn of this.listeners.get(type) ?? []) fn(value);
  }

  connect() {
    const ws = new WebSocket(this.url);
    this.ws = ws;
    ws.onopen = () => { this.open = true; this.emit('open'); };
    ws.onclose = (e) => {
      this.open = false;
      this.emit('close', e);
      setTimeout(() => this.connect(), 1000);
    };
    ws.onmessage = (e) => {
      let m;
      try { m = JSON.parse(e.data); } catch { console.warn('unparsable message'); return; }
      if (m.type === 'reply' && this.pending.has(m.id)) {
        this.pending.get(m.id)(m);
        this.pending.delete(m.id);
      }
      this.emit(m.type, m);
      // Flow control: the server sends a new frame only while one of the last few it
      // sent has been handled here (protocol.md, "ack"), so a slow page is never
      // seconds behind the cell.
      if (m.type === 'frame' && ws.readyState === WebSocket.OPEN) ws.send(`{"type":"ack","seq":${m.seq}}`);
    };
  }

  // Sends a request and resolves with the server's reply (ok, reason, command_id).
  request(body) {
    const id = this.nextId++;
    return new Promise((resolve) => {
      if (!this.open) { resolve({ ok: false, reason: 'not connected' }); return; }
      this.pending.set(id, resolve);
      this.ws.send(JSON.stringify({ ...body, id }));
    });
  }
}
