// The live page: the events of /api/events (server-sent) drawn as they come.
'use strict';

const strip = new FeatureStrip(document.getElementById('strip'));
const bars = document.getElementById('bars');
const triggerList = document.getElementById('triggers');
const $ = id => document.getElementById(id);

// What the page has seen, for people and for its test (read through window.kinedex): the
// newest triggers and summaries (a full-speed replay brings them faster than anyone reads,
// and the page may stay open for hours), and how many triggers went unlisted.
const kinedex = window.kinedex = { triggers: [], poses: 0, drawn: 0, ended: false, patterns: [], summary: null,
                                   summaries: [], unlisted: 0, performers: [], drawnOf: {} };
const kKeptTriggers = 10000, kKeptSummaries = 1000;
function keepNewest(list, n) { if (list.length > 2 * n) list.splice(0, list.length - n); }
const firedAt = new Map();  // pattern -> time its bar lit up

function setPatterns(patterns) {
  const names = patterns.map(p => p.name);
  if (names.join('\n') === kinedex.patterns.join('\n') && bars.children.length === names.length) return;
  kinedex.patterns = names;
  bars.replaceChildren(...patterns.map(p => {
    const row = document.createElement('div');
    row.className = 'bar';
    row.dataset.pattern = p.name;
    row.innerHTML = '<span></span><span class="track"><span class="fill"></span></span><span class="limit">-</span>';
    row.firstChild.textContent = p.name + (p.kind === 'segments' ? ' (segments)' : '');
    return row;
  }));
}

// Each performer's skeleton: a stream of one draws on #skeleton unnamed; a stream of several
// (MVN characters, Motive skeletons, Rokoko actors) gets a canvas each, named below it, in
// the stream's order, the first performer's on #skeleton. The first performer is number 0
// of the stream (the events' performer_index), whichever body's pose arrives first: the
// feature strip and the bars follow it, as MIDI's CCs do.
const firstBody = document.querySelector('#bodies .body');
const bodies = new Map();  // the performer's name ('' in a stream of one) -> { view, pose }
function setPerformers(names) {
  const wanted = names.length ? names : [''];
  if (wanted.join('\n') === [...bodies.keys()].join('\n')) return;
  kinedex.performers = names;
  for (const figure of [...$('bodies').children]) if (figure !== firstBody) figure.remove();
  bodies.clear();
  wanted.forEach((name, index) => bodyOf(name, index));
  $('bars-whose').textContent = names.length ? '(performer ' + names[0] + ')' : '';
}
// The body of performer number `index`, named `name` ('' in a stream of one).
function bodyOf(name, index = 0) {
  if (name && kinedex.performers[index] !== name) {
    kinedex.performers[index] = name;
    if (index === 0) $('bars-whose').textContent = '(performer ' + name + ')';
  }
  let body = bodies.get(name);
  if (body) return body;
  // A stream of one named once another body is taken in (the server names both from then
  // on): the unnamed body was performer 0's, whichever pose comes first.
  if (name && index === 0 && bodies.has('')) {
    body = bodies.get('');
    bodies.delete('');
    bodies.set(name, body);
    firstBody.dataset.performer = name;
    firstBody.querySelector('figcaption').textContent = name;
    return body;
  }
  const figure = bodies.size === 0 ? firstBody : firstBody.cloneNode(true);
  const canvas = figure.querySelector('canvas');
  figure.dataset.index = index;
  if (figure !== firstBody) {
    canvas.removeAttribute('id');
    const after = [...$('bodies').children].find(f => Number(f.dataset.index) > index);
    $('bodies').insertBefore(figure, after || null);
  }
  figure.dataset.performer = name;
  figure.querySelector('figcaption').textContent = name;
  body = { view: new SkeletonView(canvas), pose: null };
  bodies.set(name, body);
  // Several fit two to a row.
  const [width, height] = bodies.size > 1 ? [180, 260] : [360, 420];
  for (const b of bodies.values())
    if (b.view.canvas.width !== width) { b.view.canvas.width = width; b.view.canvas.height = height; }
  return body;
}
const firstPerformer = () => kinedex.performers[0] || '';
setPerformers([]);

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

const events = kinedexApi.events();
events.addEventListener('hello', e => {
  const s = JSON.parse(e.data);
  if (s.live) {
    setPatterns(s.live.patterns);
    setPerformers(s.live.performers || []);
    showExamples(s.live.examples);
    $('record-limit').textContent = 'a recording keeps at most ' + s.live.record_limit_s + ' s';
    // Opened after the stream started: no `stream` event comes until the next pass.
    $('source').textContent = s.live.running ? s.live.device + ' at ' + s.live.fps + ' frames/s'
                                             : 'waiting for ' + s.live.device;
  } else $('source').textContent = 'no live stream: start kinedex serve with --device';
  $('source').className = 'dim';
  kinedex.connected = true;
});
// A looping replay starts a stream (and ends one, with a summary) on every pass: the page
// says so once a second at most, so that a fast loop does not keep it busy.
let lastStreamNote = -Infinity;
events.addEventListener('stream', e => {
  const s = JSON.parse(e.data);
  setPatterns(s.patterns);
  setPerformers(s.performers || []);
  const now = performance.now();
  if (now - lastStreamNote < 1000) return;
  lastStreamNote = now;
  // A replay as fast as it goes sends a few poses a second: far apart in the motion, one
  // unrelated to the next, they show the stream, not a movement.
  $('source').textContent = s.source + ' at ' + s.fps + ' frames/s' +
    (s.unpaced ? ', as fast as it goes: the skeleton shows ' + s.display_hz + ' poses a second' : '');
  logEvent('stream: ' + s.source);
});
// Events are drawn once per animation frame: a replay far faster than real time sends
// triggers by the burst, and the page keeps up by drawing only what shows.
let posed = false;  // a pose came since the last drawing
let newTriggers = [];
let drawScheduled = false;
// The page draws at most once per pose (the server sends 30 a second), so that a pose and a
// progress tick arriving apart make one frame, not two: each frame drawn costs the browser
// CPU the pipeline may want (docs/design.md). live.html?every=MS changes the limit.
const drawEvery = Number(new URLSearchParams(location.search).get('every') || 33);
let lastDraw = 0, lastFigures = 0;
function scheduleDraw() {
  if (drawScheduled) return;
  drawScheduled = true;
  const wait = lastDraw + drawEvery - performance.now();
  if (wait > 0) setTimeout(() => requestAnimationFrame(draw), wait);
  else requestAnimationFrame(draw);
}
// The trigger list follows the triggers at once while they come at a pace people read;
// a flood (a replay far faster than real time) updates it four times a second, since
// every update costs the browser a layout of the list (docs/design.md). A token bucket:
// a burst of five goes at once.
const kListed = 100;
let listTokens = 5, listRefilled = 0, listWaiting = false;
function mayList(now) {
  listTokens = Math.min(5, listTokens + (now - listRefilled) * 4 / 1000);
  listRefilled = now;
  if (listTokens >= 1) {
    listTokens -= 1;
    return true;
  }
  if (!listWaiting) {  // list what waits once a token is back
    listWaiting = true;
    setTimeout(() => { listWaiting = false; scheduleDraw(); }, (1 - listTokens) * 250);
  }
  return false;
}
function draw() {
  drawScheduled = false;
  lastDraw = performance.now();
  if (latestProgress) {
    drawProgress(latestProgress);
    latestProgress = null;
  }
  if (posed) {
    posed = false;
    for (const [name, body] of bodies) {
      const p = body.pose;
      if (!p) continue;
      body.pose = null;
      body.view.draw(p.joints);
      kinedex.drawnOf[name] = (kinedex.drawnOf[name] || 0) + 1;
      if (name !== firstPerformer()) continue;
      ++kinedex.drawn;
      strip.push(p.features);
      // Figures as text a few times a second: text changes cost a layout.
      if (lastDraw - lastFigures > 250) {
        lastFigures = lastDraw;
        $('frame').textContent = 'frame ' + p.frame + ' (' + p.t.toFixed(1) + ' s)';
        $('dropped').textContent = 'poses dropped ' + p.tap_dropped;
      }
    }
  }
  if (newTriggers.length && mayList(lastDraw)) {
    // On the page from now: the delay from the frame's arrival in the pipeline to here.
    const drawnAt = Date.now();
    const shown = newTriggers.slice(-kListed);
    for (const x of shown) x.record.delay_ms = drawnAt - x.t.wall_ms;
    newTriggers = [];
    triggerList.prepend(...shown.reverse().map(({ t, record }) => {
      const delay = record.delay_ms;
      const li = document.createElement('li');
      li.innerHTML = '<span class="performer"></span><span class="trigger-name"></span> <span class="dim"></span>';
      li.dataset.performer = t.performer || '';
      li.firstChild.textContent = t.performer ? t.performer + ':' : '';
      li.children[1].textContent = t.pattern;
      li.lastChild.textContent = 'frame ' + t.frame + ', ' + t.t.toFixed(2) + ' s, score ' + t.score.toFixed(3) +
        ', ' + delay.toFixed(0) + ' ms after its frame';
      return li;
    }));
    while (triggerList.children.length > kListed) triggerList.lastChild.remove();
    for (const { t } of shown) {
      const row = bars.querySelector(`[data-pattern="${CSS.escape(t.pattern)}"]`);
      if (row) { row.classList.add('fired'); firedAt.set(t.pattern, performance.now()); }
    }
    const recent = kinedex.triggers.slice(-50);
    $('latency').textContent = 'trigger latency ' + median(recent.map(x => x.latency_us)).toFixed(0) + ' us';
    $('delay').textContent = 'page delay ' + median(recent.map(x => x.delay_ms)).toFixed(0) + ' ms';
    if (kinedex.unlisted) $('unlisted').textContent = '(' + kinedex.unlisted + ' more fired faster than listed)';
  }
}
events.addEventListener('pose', e => {
  const p = JSON.parse(e.data);
  bodyOf(p.performer || '', p.performer_index || 0).pose = p;
  posed = true;
  ++kinedex.poses;
  scheduleDraw();
});
events.addEventListener('triggers', e => {
  const now = Date.now();
  const message = JSON.parse(e.data);
  for (const t of message.triggers) {
    // received_ms: the frame's arrival in the pipeline -> the event here; delay_ms (set when
    // drawn): -> on the page.
    const record = { pattern: t.pattern, frame: t.frame, received_ms: now - t.wall_ms, delay_ms: null,
                     latency_us: t.latency_us, performer: t.performer || '' };
    kinedex.triggers.push(record);
    newTriggers.push({ t, record });
  }
  // Those the server did not list, and those more than a list's worth waiting here.
  kinedex.unlisted += message.unlisted || 0;
  if (newTriggers.length > kListed) kinedex.unlisted += newTriggers.splice(0, newTriggers.length - kListed).length;
  keepNewest(kinedex.triggers, kKeptTriggers);
  scheduleDraw();
});
let latestProgress = null;
events.addEventListener('progress', e => {
  // Only the first performer's tick is kept: another's arriving after it must not hide it.
  if (!progressWhose(e.data)) return;
  latestProgress = e.data;
  scheduleDraw();
});
// Several performers: the bars are the first one's, number 0 (the others' ticks are passed by).
function progressWhose(data) {
  const c = JSON.parse(data);
  return (c.performer_index || 0) === 0 ? c : null;
}
function drawProgress(data) {
  const c = progressWhose(data);
  if (!c) return;
  const now = performance.now();
  for (const p of c.patterns) {
    const row = bars.querySelector(`[data-pattern="${CSS.escape(p.name)}"]`);
    if (!row) continue;
    // A transform, not a width: the bar moves without a layout of the page.
    const fill = row.querySelector('.fill');
    const scale = 'scaleX(' + p.progress.toFixed(2) + ')';
    if (fill.style.transform !== scale) fill.style.transform = scale;
    // How far the match so far is from firing: its distance as a share of the threshold.
    const left = p.progress > 0 ? (100 * p.distance).toFixed(0) + '% of limit' : '-';
    const limit = row.querySelector('.limit');
    if (limit.textContent !== left) limit.textContent = left;
    row.classList.toggle('on', p.on);
    if (row.classList.contains('fired') && now - (firedAt.get(p.name) || 0) > 400) row.classList.remove('fired');
  }
}
events.addEventListener('patterns', e => {
  setPatterns(JSON.parse(e.data).patterns);
  logEvent('patterns now: ' + kinedex.patterns.join(', '));
});
events.addEventListener('source', e => {
  const s = JSON.parse(e.data);
  logEvent(s.t.toFixed(1) + ' s ' + s.event + ': ' + s.detail);
});
let lastSummaryNote = -Infinity;
events.addEventListener('summary', e => {
  const s = kinedex.summary = JSON.parse(e.data);
  kinedex.summaries.push(s);
  keepNewest(kinedex.summaries, kKeptSummaries);
  const now = performance.now();
  if (now - lastSummaryNote < 1000) return;
  lastSummaryNote = now;
  logEvent('stream ended: ' + s.frames + ' frames, ' + s.triggers + ' triggers, ' + s.dropped + ' dropped, trigger latency p50 ' +
    s.trigger_latency_p50_us.toFixed(0) + ' us, p99 ' + s.trigger_latency_p99_us.toFixed(0) + ' us');
});
events.addEventListener('end', () => { kinedex.ended = true; $('source').textContent += ' (ended)'; });
events.addEventListener('error', e => {
  if (e.data) logEvent('error: ' + JSON.parse(e.data).detail);
  else serverGone();  // the connection, not the server's own `error` event
});

// When the server stops, nothing on the page may look live: the skeleton and the bars
// are cleared and the page says so. The browser retries the event stream by itself; once
// the server answers, `hello` restores the page. A server started again has a new token:
// the page then says to open the address it prints.
function serverGone() {
  if (kinedex.connected === false) return;
  kinedex.connected = false;
  for (const body of bodies.values()) body.view.draw(null);
  for (const fill of bars.querySelectorAll('.fill')) fill.style.transform = 'scaleX(0)';
  for (const row of bars.children) row.classList.remove('on', 'fired');
  $('source').textContent = 'the server is gone (kinedex serve stopped or unreachable): waiting for it...';
  $('source').className = 'error';
  watchForServer();
}
function watchForServer() {
  setTimeout(async () => {
    if (kinedex.connected) return;
    try {
      await kinedexApi.get('api/state');
      if (events.readyState === EventSource.CLOSED) location.reload();
    } catch (err) {
      if (/token/i.test(err.message))
        $('source').textContent = 'kinedex serve was started again: open the address it printed (its token is new)';
      watchForServer();
    }
  }, 2000);
}

// Recording examples and learning a pattern.
function showExamples(examples) {
  const names = Object.keys(examples || {});
  $('examples').textContent = names.length ? names.map(n => n + ': ' + examples[n]).join(', ') : 'no examples yet';
}
const post = kinedexApi.post;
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
      const r = await post('api/record/stop', { label });
      say('kept ' + r.frames + ' frames as an example of ' + r.label + ' (' + r.examples_of_label + ' so far)' +
        (r.warning ? '; ' + r.warning : ''));
      const s = await kinedexApi.get('api/state');
      showExamples(s.live.examples);
    }
  } catch (err) { say(err.message, true); }
}
$('record').addEventListener('click', toggleRecording);
document.addEventListener('keydown', e => { if (e.key === 'r' && e.target.tagName !== 'INPUT') toggleRecording(); });
$('learn').addEventListener('click', async () => {
  try {
    const r = await post('api/learn', { label: $('label').value.trim() });
    say('learned ' + r.pattern + ' from ' + r.examples + ' examples and ' + r.negatives + ' negatives (threshold ' +
      r.threshold.toFixed(3) + ')' + (r.live ? ', live now' : '') + (r.warning ? '; ' + r.warning : ''));
  } catch (err) { say(err.message, true); }
});
