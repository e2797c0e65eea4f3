// The dashboard: one connection, one panel module per area of the page.
import { Connection } from './connection.js';
import { ScenePanel } from './panels/scene3d.js';
import { AttentionPanel } from './panels/attention.js';
import { ExecutivePanel } from './panels/executive.js';
import { EventsPanel } from './panels/events.js';
import { ControlsPanel } from './panels/controls.js';
import { FiguresPanel } from './panels/figures.js';
import { DivergencePanel } from './panels/divergence.js';

const $ = (id) => document.getElementById(id);
const debug = (window.heed = { frames: 0, ticks: 0, dropped: 0, events: 0, status: null, info: null });

const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
const connection = new Connection(url);
const scene = new ScenePanel($('scene'), $('costmap-toggle'), debug);
const attention = new AttentionPanel($('attention'), debug);
const executive = new ExecutivePanel($('executive'));
const events = new EventsPanel($('events'), debug);
const figures = new FiguresPanel($('figures'));
const controls = new ControlsPanel($('controls'), connection);
const divergence = new DivergencePanel($('divergence-block'), $('divergence'), debug);
debug.scene = scene;
debug.attention = attention;

connection.on('open', () => { $('connection').textContent = 'connected'; $('connection').className = 'badge ok'; });
connection.on('close', () => { $('connection').textContent = 'disconnected'; $('connection').className = 'badge bad'; });
connection.on('hello', (m) => {
  debug.info = m.info;
  attention.setBehaviours(m.info.behaviours ?? []);
  controls.setInfo(m.info);
});
connection.on('frame', (m) => {
  debug.frames++;
  if (m.ticks?.length) { attention.addTicks(m.ticks); debug.ticks += m.ticks.length; }
  if (m.attention) { executive.update(m.attention); attention.setState(m.attention); figures.attention(m.attention); scene.setTarget(m.attention.task_object); }
  if (m.world) { scene.update(m.world); $('clock').textContent = `t = ${(m.world.stamp_ns / 1e9).toFixed(2)} s`; }
  if (m.facts) { figures.facts(m.facts); scene.setFacts(m.facts); }
  if (m.divergence) { divergence.add(m.divergence); scene.setMirror(m.divergence); }
});
connection.on('event', (m) => { events.add(m.event); figures.event(m.event); });
connection.on('status', (m) => {
  debug.status = m.status;
  const s = m.status;
  const el = $('scenario-status');
  el.textContent = `${s.scenario || '—'}: ${s.state}`;
  el.className = 'badge ' + (s.state === 'running' ? 'ok' : s.state.startsWith('failed') ? 'bad' : '');
  controls.status(s);
  if (s.session_id !== debug.session) { debug.session = s.session_id; attention.clear(); figures.reset(); divergence.reset(); }
});
connection.on('dropped', (m) => {
  debug.dropped = m.total;
  const el = $('drops');
  el.textContent = `${m.total} frames dropped (slow connection)`;
  el.className = 'badge warn';
});
connection.on('error', (m) => console.warn('server:', m.reason));
