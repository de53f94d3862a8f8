// The show page: the server's show (the "show" events and the state in "hello") is the
// only truth: every control posts a change and the page redraws from what comes back, so
// every tab shows the same arm switch, recording and takes.
'use strict';

const $ = id => document.getElementById(id);
const view = new SkeletonView($('skeleton'));
// What the page has seen, for its test (window.kinedex).
const kinedex = window.kinedex = { show: null, takes: [], recording: false, triggers: [], poses: 0 };

function say(text, error) {
  const li = document.createElement('li');
  li.textContent = new Date().toLocaleTimeString() + ' ' + text;
  if (error) li.className = 'error';
  $('messages').prepend(li);
  while ($('messages').children.length > 50) $('messages').lastChild.remove();
}
async function post(path, body) {
  try { return await kinedexApi.post(path, body); } catch (e) { say(path + ': ' + e.message, true); throw e; }
}

function drawArm(show) {
  const b = $('arm-banner');
  b.className = 'banner ' + (show.armed ? 'armed' : 'disarmed');
  b.textContent = show.armed ? 'ARMED: cues are sent' : 'DISARMED: nothing is sent';
  $('arm').textContent = show.armed ? 'Disarm' : 'Arm';
  $('sent').textContent = show.sent + ' cues sent, ' + show.withheld + ' withheld';
}

function cell(row, child) { const td = document.createElement('td'); if (child !== undefined) td.append(child); row.append(td); return td; }
function input(value, size, onchange) {
  const i = document.createElement('input');
  i.value = value; i.size = size;
  i.addEventListener('change', () => onchange(i.value));
  return i;
}
function button(text, onclick) { const b = document.createElement('button'); b.textContent = text; b.addEventListener('click', onclick); return b; }

// ---- MIDI cues (a pattern's note, and its progress as a CC) ----
function midiText(m) {
  return m ? m.channel + ':' + m.note + (m.velocity !== 100 ? '@' + m.velocity : '') + (m.cc !== undefined ? ' cc' + m.cc : '') : '';
}
function midiInput(p) {
  const i = input(midiText(p.midi), 12, v => {
    const m = /^(\d+):(\d+)(?:@(\d+))?(?:\s+cc(\d+))?$/.exec(v.trim());
    if (v.trim() && !m) { say(p.name + ': a MIDI cue reads CHANNEL:NOTE[@VELOCITY][ ccN], e.g. 1:60 or 2:36@90 cc20', true); i.value = midiText(p.midi); return; }
    const cue = m && { channel: +m[1], note: +m[2], length_s: p.midi ? p.midi.length_s : 0.2 };
    if (m && m[3] !== undefined) cue.velocity = +m[3];
    if (m && m[4] !== undefined) cue.cc = +m[4];
    post('api/show/pattern', { name: p.name, midi: cue }).catch(() => { i.value = midiText(p.midi); });
  });
  i.className = 'midi-cue';
  i.placeholder = 'none';
  return i;
}
function midiOutput() {
  const port = $('midi-port').value.trim();
  return port ? { port, virtual_port: $('midi-virtual').checked } : null;
}
function drawMidiOutput(show) {
  const m = show.outputs.midi;
  $('midi-port').value = m ? m.port : '';
  $('midi-virtual').checked = m ? m.virtual_port : true;
  $('midi-state').textContent = show.midi_port ? 'sending: ' + show.midi_port : 'no MIDI out (give a port and save)';
}
// ---- end of MIDI cues ----

function drawPatterns(show) {
  const body = $('patterns').tBodies[0];
  body.replaceChildren(...show.patterns.map(p => {
    const row = document.createElement('tr');
    row.dataset.pattern = p.name;
    if (!p.loaded) row.className = 'missing';
    cell(row, p.name + (p.loaded ? '' : ' (no file)'));
    const on = document.createElement('input');
    on.type = 'checkbox'; on.checked = p.enabled;
    on.addEventListener('change', () => post('api/show/pattern', { name: p.name, enabled: on.checked }));
    cell(row, on);
    const slider = document.createElement('input');
    slider.type = 'range'; slider.min = Math.log2(0.25); slider.max = Math.log2(4); slider.step = 0.05;
    slider.value = Math.log2(p.sensitivity);
    slider.title = 'threshold times ' + p.sensitivity.toFixed(2);
    slider.addEventListener('change', () => post('api/show/pattern', { name: p.name, sensitivity: +(2 ** slider.value).toFixed(3) }));
    const td = cell(row, slider);
    td.append(' x' + p.sensitivity.toFixed(2));
    const osc = cell(row, input(p.osc && p.osc.address || '', 16,
                                v => post('api/show/pattern', { name: p.name, osc: v ? { address: v } : null })));
    osc.firstChild.placeholder = show.outputs.osc_address;  // what its cue is without one of its own
    cell(row, midiInput(p)).title = 'CHANNEL:NOTE, then @VELOCITY and ccN (its progress) if wanted: 1:60@100 cc20 (empty: none)';
    cell(row, button('Test', () => post('api/show/fire', { name: p.name }).then(() => say('fired ' + p.name))));
    cell(row, '-').className = 'fired-at';
    return row;
  }));
}

function drawTakes(takes) {
  kinedex.takes = takes;
  document.dispatchEvent(new CustomEvent('kinedex-takes', { detail: takes }));  // takes.js
  $('takes').tBodies[0].replaceChildren(...takes.map(t => {
    const row = document.createElement('tr');
    row.dataset.take = t.id;
    cell(row, t.id);
    cell(row, input(t.label, 14, v => post('api/show/take', { id: t.id, label: v }).then(r => drawTakes(r.takes))));
    cell(row, t.seconds.toFixed(1));
    cell(row, button('Delete', () => {
      if (confirm('Delete ' + t.id + (t.label ? ' (' + t.label + ')' : '') + '? Its files go.'))
        post('api/show/take/delete', { id: t.id }).then(r => drawTakes(r.takes));
    }));
    return row;
  }));
}

function drawShow(show) {
  kinedex.show = show;
  document.dispatchEvent(new CustomEvent('kinedex-show', { detail: show }));  // takes.js
  $('folder').textContent = show.folder;
  drawArm(show);
  drawPatterns(show);
  $('osc').value = show.outputs.osc.join(' ');
  $('presets').value = show.outputs.osc_presets.join(' ');
  $('osc-address').value = show.outputs.osc_address;
  $('continuous').value = show.outputs.continuous_hz;
  drawMidiOutput(show);
}

function drawRecording(r) {
  kinedex.recording = r.recording;
  $('record').textContent = r.recording ? 'Stop' : 'Record';
  $('record').classList.toggle('recording', r.recording);
  $('record-state').textContent = r.recording ? 'recording...' : 'not recording';
}

$('arm').addEventListener('click', () => post('api/show/arm', { armed: !kinedex.show.armed }));
$('record').addEventListener('click', async () => {
  if (!kinedex.recording) return post('api/record/start', {});
  const r = await post('api/record/stop', { label: $('label').value });
  say('kept ' + r.take + (r.label ? ' as ' + r.label : ', unlabelled') + (r.warning ? ': ' + r.warning : ''));
});
document.addEventListener('keydown', e => { if (e.key === 'r' && e.target.tagName !== 'INPUT') $('record').click(); });
$('learn').addEventListener('click', async () => {
  const r = await post('api/learn', { label: $('learn-label').value });
  say('learned ' + r.pattern + ' from ' + r.examples + ' takes (' + r.negatives + ' others)' + (r.warning ? ': ' + r.warning : ''));
});
$('save-outputs').addEventListener('click', () => {
  const words = s => s.split(/[\s,]+/).filter(Boolean);
  post('api/show/outputs', { osc: words($('osc').value), osc_presets: words($('presets').value),
                             osc_address: $('osc-address').value, continuous_hz: +$('continuous').value || 0,
                             json: kinedex.show.outputs.json, midi: midiOutput() })
    .then(() => say('outputs saved'));
});

let latestPose = null, drawing = false;
const events = kinedexApi.events();
events.addEventListener('hello', e => {
  const s = JSON.parse(e.data);
  drawShow(s.show);
  drawTakes(s.takes);
  drawRecording(s.live);
  kinedex.firstPerformer = (s.live.performers || [])[0] || '';
  $('control').textContent = 'control in: osc.udp port ' + s.control.port + ' (docs/osc.md)';
  $('source').textContent = s.live.device + (s.live.fps ? ' at ' + s.live.fps + ' frames/s' : '');
});
events.addEventListener('show', e => drawShow(JSON.parse(e.data)));
events.addEventListener('takes', e => drawTakes(JSON.parse(e.data).takes));
events.addEventListener('recording', e => drawRecording(JSON.parse(e.data)));
events.addEventListener('control', e => { const c = JSON.parse(e.data); say('control in: ' + (c.done || c.error), !!c.error); });
events.addEventListener('error', e => { if (e.data) say(JSON.parse(e.data).detail, true); });
events.addEventListener('pose', e => {
  // Several performers: the show's skeleton is the first one's (the one its takes record;
  // the server sends it first).
  const p = JSON.parse(e.data);
  if (p.performer && p.performer !== (kinedex.firstPerformer = kinedex.firstPerformer || p.performer)) return;
  latestPose = p;
  ++kinedex.poses;
  if (!drawing) { drawing = true; requestAnimationFrame(() => { drawing = false; view.draw(latestPose.joints); }); }
});
events.addEventListener('triggers', e => {
  for (const t of JSON.parse(e.data).triggers) {
    kinedex.triggers.push(t);
    const row = document.querySelector('#patterns tr[data-pattern="' + CSS.escape(t.pattern) + '"]');
    if (!row) continue;
    row.querySelector('.fired-at').textContent = t.t.toFixed(2) + ' s';
    row.classList.add('fired');
    setTimeout(() => row.classList.remove('fired'), 300);
  }
});
// The counts move with every cue: read again every two seconds.
setInterval(() => kinedexApi.get('api/state').then(s => {
  $('sent').textContent = s.show.sent + ' cues sent, ' + s.show.withheld + ' withheld';
}).catch(() => {}), 2000);
events.onerror = () => {
  const b = $('arm-banner');
  b.className = 'banner gone';
  b.textContent = 'The show is not answering (stopped?): reconnecting...';
};
