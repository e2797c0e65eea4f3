// The event log: newest first, bounded.
export class EventsPanel {
  constructor(root, debug) { this.root = root; this.debug = debug; this.max = 200; }

  add(e) {
    this.debug.events++;
    const li = document.createElement('li');
    li.className = e.level;
    const t = document.createElement('span');
    t.className = 't';
    t.textContent = `${(e.stamp_ns / 1e9).toFixed(2)}s ${e.source}/${e.kind}`;
    li.append(t, document.createTextNode(e.detail));
    this.root.prepend(li);
    while (this.root.children.length > this.max) this.root.lastChild.remove();
  }
}
