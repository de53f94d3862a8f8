// The live page: the events of /api/events (server-sent) drawn as they come.
'use strict';

const view = new SkeletonView(document.getElementById('skeleton'));
const strip = new FeatureStrip(document.getElementById('strip'));
const bars = document.getElementById('bars');
const triggerList = document.getElementById('triggers');
const $ = id => document.getElementById(id);

// What the page has seen, for people and for its test (read through window.kinedex).
const kinedex = window.kinedex = { triggers: [], poses: 0, ended: false, patterns: [], summary: null, summaries: [] };
let fps = 0;
const firedAt = new Map();  // pattern -> time its bar lit up

function setPatterns(patterns) {
  kinedex.patterns = patterns.map(p => p.name);
  bars.replaceChildren(...patterns.map(p => {
    const row = document.createElement('div');
    row.className = 'bar';
    row.dataset.pattern = p.name;
    row.innerHTML = '<span></span><span class="track"><span class="fill" style="width:0%"></span></span><span class="limit">-</span>';
    row.firstChild.textContent = p.name + (p.kind === 'segments' ? ' (segments)' : '');
    return row;
  }));
}

function logEvent(text) {
  const li = document.createElement('li');
  li.textContent = text;
  $('events').prepend(li);
  while ($('events').children.length > 50) $('events').lastChild.remove();
}

function median(values) {
  if (!values.length) return 0;
  const s = [...values].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
}

const events = new EventSource('api/events');
events.addEventListener('hello', e => {
  const s = JSON.parse(e.data);
  if (s.live) {
    setPatterns(s.live.patterns);
    fps = s.live.fps;
    showExamples(s.live.examples);
  } else $('source').textContent = 'no live stream: start kinedex serve with --device';
});
events.addEventListener('stream', e => {
  const s = JSON.parse(e.data);
  fps = s.fps;
  setPatterns(s.patterns);
  $('source').textContent = s.source + ' at ' + s.fps + ' frames/s';
  logEvent('stream: ' + s.source);
});
events.addEventListener('pose', e => {
  const p = JSON.parse(e.data);
  ++kinedex.poses;
  view.draw(p.joints);
  strip.push(p.features);
  $('frame').textContent = 'frame ' + p.frame + ' (' + p.t.toFixed(1) + ' s)';
  $('dropped').textContent = 'poses dropped ' + p.tap_dropped;
});
events.addEventListener('trigger', e => {
  const t = JSON.parse(e.data);
  const delay = Date.now() - t.wall_ms;  // the frame's arrival in the pipeline -> shown here
  kinedex.triggers.push({ pattern: t.pattern, frame: t.frame, delay_ms: delay, latency_us: t.latency_us });
  const li = document.createElement('li');
  li.innerHTML = '<span class="trigger-name"></span> <span class="dim"></span>';
  li.firstChild.textContent = t.pattern;
  li.lastChild.textContent = 'frame ' + t.frame + ', ' + t.t.toFixed(2) + ' s, score ' + t.score.toFixed(3) +
    ', ' + delay.toFixed(0) + ' ms after its frame';
  triggerList.prepend(li);
  while (triggerList.children.length > 100) triggerList.lastChild.remove();
  const row = bars.querySelector(`[data-pattern="${CSS.escape(t.pattern)}"]`);
  if (row) { row.classList.add('fired'); firedAt.set(t.pattern, performance.now()); }
  const recent = kinedex.triggers.slice(-50);
  $('latency').textContent = 'trigger latency ' + median(recent.map(x => x.latency_us)).toFixed(0) + ' us';
  $('delay').textContent = 'page delay ' + median(recent.map(x => x.delay_ms)).toFixed(0) + ' ms';
});
events.addEventListener('progress', e => {
  const c = JSON.parse(e.data);
  const now = performance.now();
  for (const p of c.patterns) {
    const row = bars.querySelector(`[data-pattern="${CSS.escape(p.name)}"]`);
    if (!row) continue;
    row.querySelector('.fill').style.width = (100 * p.progress).toFixed(0) + '%';
    row.querySelector('.limit').textContent = p.progress > 0 ? (100 * (1 - p.distance)).toFixed(0) + '% left' : '-';
    row.classList.toggle('on', p.on);
    if (row.classList.contains('fired') && now - (firedAt.get(p.name) || 0) > 400) row.classList.remove('fired');
  }
});
events.addEventListener('patterns', e => {
  setPatterns(JSON.parse(e.data).patterns);
  logEvent('patterns now: ' + kinedex.patterns.join(', '));
});
events.addEventListener('source', e => {
  const s = JSON.parse(e.data);
  logEvent(s.t.toFixed(1) + ' s ' + s.event + ': ' + s.detail);
});
events.addEventListener('summary', e => {
  const s = kinedex.summary = JSON.parse(e.data);
  kinedex.summaries.push(s);
  logEvent('stream ended: ' + s.frames + ' frames, ' + s.triggers + ' triggers, ' + s.dropped + ' dropped, trigger latency p50 ' +
    s.trigger_latency_p50_us.toFixed(0) + ' us, p99 ' + s.trigger_latency_p99_us.toFixed(0) + ' us');
});
events.addEventListener('end', () => { kinedex.ended = true; $('source').textContent += ' (ended)'; });
events.addEventListener('error', e => { if (e.data) logEvent('error: ' + JSON.parse(e.data).detail); });

// Recording examples and learning a pattern.
function showExamples(examples) {
  const names = Object.keys(examples || {});
  $('examples').textContent = names.length ? names.map(n => n + ': ' + examples[n]).join(', ') : 'no examples yet';
}
async function post(path) {
  const r = await fetch(path, { method: 'POST' });
  const body = await r.json();
  if (!r.ok) throw new Error(body.error);
  return body;
}
function say(text, error) {
  $('record-status').textContent = text;
  $('record-status').className = error ? 'error' : 'dim';
}
let recording = false;
async function toggleRecording() {
  try {
    if (!recording) {
      await post('api/record/start');
      recording = true;
      $('record').textContent = 'Stop';
      $('record').classList.add('recording');
      say('recording...');
    } else {
      recording = false;
      $('record').textContent = 'Record';
      $('record').classList.remove('recording');
      const label = $('label').value.trim();
      const r = await post('api/record/stop?label=' + encodeURIComponent(label));
      say('kept ' + r.frames + ' frames as an example of ' + r.label + ' (' + r.examples_of_label + ' so far)');
      const s = await (await fetch('api/state')).json();
      showExamples(s.live.examples);
    }
  } catch (err) { say(err.message, true); }
}
$('record').addEventListener('click', toggleRecording);
document.addEventListener('keydown', e => { if (e.key === 'r' && e.target.tagName !== 'INPUT') toggleRecording(); });
$('learn').addEventListener('click', async () => {
  try {
    const r = await post('api/learn?label=' + encodeURIComponent($('label').value.trim()));
    say('learned ' + r.pattern + ' from ' + r.examples + ' examples and ' + r.negatives + ' negatives (threshold ' +
      r.threshold.toFixed(3) + ')' + (r.live ? ', live now' : '') + (r.warning ? '; ' + r.warning : ''));
  } catch (err) { say(err.message, true); }
});
