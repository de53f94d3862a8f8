// The show page's takes played and marked (cli/show_takes_api.hpp): a take's poses drawn as
// a skeleton (skeleton.js's front view) at the take's rate, with play, pause and a scrubber;
// and under every take a timeline with a lane per live pattern, marked where the pattern
// would fire on the take at its sensitivity. The marks are the server's: the take replayed
// through the live pipeline at that sensitivity (what `kinedex replay TAKE.bvh` fires), asked
// again while a sensitivity slider is dragged, so a performer tunes it before the show.
// It reads the takes and the show from show.js's "kinedex-takes" and "kinedex-show" events.
'use strict';

(() => {
  const $ = id => document.getElementById(id);
  const PATTERN_COLOURS = ['#ffb74d', '#81c784', '#e57373', '#ba68c8', '#fff176', '#4db6ac'];
  const LANE_PX = 14;          // a pattern's lane on a timeline
  const TIMELINE_PX = 520;     // a timeline's width: frame f of n is marked at floor(f / n * width)
  const DRAG_WAIT_MS = 120;    // a dragged slider's marks are asked for once it rests this long
  const MAX_CACHED = 1000;     // marks kept (take, pattern, sensitivity)

  // What the page holds, for its test (window.kinedex.review).
  const review = window.kinedex.review = {
    take: null, index: 0, frame: 0, poses: 0, playing: false, drawn: 0, marks: {}, asking: 0,
  };
  let takes = [], patterns = [];       // the takes; the loaded patterns [{name, sensitivity}]
  const dragged = new Map();           // pattern name -> sensitivity while its slider is dragged
  const cache = new Map();             // 'id|pattern|sensitivity' -> {frames, take_frames}
  let generation = 0, dragTimer = null;
  let player = null;                   // {id, fps, step, poses, takeFrames, joints: Float32Array}
  let startTime = 0, startIndex = 0;

  const panel = $('take-review');
  panel.innerHTML = `<h2>Play a take, see where patterns fire</h2>
    <canvas id="take-skeleton" width="320" height="300"></canvas>
    <p><button id="take-play" disabled>Play</button>
      <input id="take-scrub" type="range" min="0" max="0" value="0" step="1" disabled>
      <span id="take-time" class="dim">choose a take below</span></p>
    <p id="take-legend" class="dim"></p>
    <div id="take-lines"></div>
    <p class="dim">A mark is where the pattern would fire on the take at the sensitivity its slider shows
      (the take replayed through the show's matcher); drag a slider to see them move. Click a timeline to play from there.</p>`;
  const view = { skeleton: null };

  function sensitivityOf(p) { return dragged.has(p.name) ? dragged.get(p.name) : p.sensitivity; }
  function keyOf(id, p) { return id + '|' + p.name + '|' + sensitivityOf(p).toFixed(3); }

  function drawLegend() {
    const legend = $('take-legend');
    legend.replaceChildren(...patterns.map((p, i) => {
      const s = document.createElement('span');
      s.style.color = PATTERN_COLOURS[i % PATTERN_COLOURS.length];
      s.textContent = '\u25A0 ' + p.name + ' x' + sensitivityOf(p).toFixed(2) + '  ';
      return s;
    }));
    if (!patterns.length) legend.textContent = 'no live pattern: learn one to see where it fires';
  }

  function drawTimeline(take) {
    const canvas = document.querySelector('#take-lines canvas[data-take="' + CSS.escape(take.id) + '"]');
    if (!canvas) return;
    canvas.height = Math.max(1, patterns.length) * LANE_PX + 2;
    const ctx = canvas.getContext('2d');
    ctx.fillStyle = KINEDEX_BACKGROUND;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    const marks = review.marks[take.id] = {};
    patterns.forEach((p, lane) => {
      const y = lane * LANE_PX + 2;
      ctx.fillStyle = '#262a31';
      ctx.fillRect(0, y, canvas.width, LANE_PX - 2);
      const got = cache.get(keyOf(take.id, p));
      if (!got) return;
      marks[p.name] = { sensitivity: sensitivityOf(p), frames: got.frames, take_frames: got.take_frames };
      ctx.fillStyle = PATTERN_COLOURS[lane % PATTERN_COLOURS.length];
      for (const f of got.frames) {
        const x = Math.floor(f / got.take_frames * canvas.width);
        ctx.fillRect(x - 1, y, 3, LANE_PX - 2);
      }
    });
    if (player && player.id === take.id) {
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(Math.floor(review.frame / player.takeFrames * canvas.width), 0, 1, canvas.height);
    }
  }

  function drawTakes() {
    $('take-lines').replaceChildren(...takes.map(t => {
      const row = document.createElement('div');
      row.className = 'take-line';
      const play = document.createElement('button');
      play.textContent = '\u25B6';
      play.title = 'play ' + t.id;
      play.addEventListener('click', () => open(t.id, 0, true));
      const name = document.createElement('span');
      name.textContent = t.id + (t.label ? ' ' + t.label : ' (unlabelled)') + ' ' + t.seconds.toFixed(1) + ' s';
      const canvas = document.createElement('canvas');
      canvas.width = TIMELINE_PX;
      canvas.dataset.take = t.id;
      canvas.title = 'click to play ' + t.id + ' from there';
      canvas.addEventListener('click', e => {
        const frames = (player && player.id === t.id) ? player.takeFrames : t.frames;
        open(t.id, Math.floor(e.offsetX / canvas.width * frames), false);
      });
      row.append(play, ' ', name, document.createElement('br'), canvas);
      return row;
    }));
    takes.forEach(drawTimeline);
  }

  // Every timeline's marks that are not known yet, one request at a time (the server
  // replays one take at a time anyway); a newer round stops an older one.
  async function askMarks() {
    const mine = ++generation;
    const wanted = [];
    for (const t of takes) for (const p of patterns) if (!cache.has(keyOf(t.id, p))) wanted.push([t, p]);
    review.asking = wanted.length;
    for (const [t, p] of wanted) {
      if (mine !== generation) return;
      const key = keyOf(t.id, p);
      if (cache.has(key)) { --review.asking; continue; }
      try {
        const r = await kinedexApi.get('api/show/take/marks?id=' + encodeURIComponent(t.id) + '&pattern=' +
                                       encodeURIComponent(p.name) + '&sensitivity=' + sensitivityOf(p).toFixed(3));
        if (cache.size >= MAX_CACHED) cache.clear();
        cache.set(key, { frames: r.fires.map(f => f.frame), take_frames: r.take_frames });
      } catch (e) {
        cache.set(key, { frames: [], take_frames: t.frames || 1 });  // shown empty, not asked again
        $('take-time').textContent = 'marks of ' + t.id + ': ' + e.message;
      }
      if (mine === generation) { --review.asking; drawTimeline(t); }
    }
  }

  // The player.
  function show(index) {
    if (!player) return;
    review.index = Math.max(0, Math.min(player.poses - 1, index));
    review.frame = review.index * player.step;
    view.skeleton.draw(player.joints.subarray(review.index * 72, review.index * 72 + 72));
    ++review.drawn;
    $('take-scrub').value = review.index;
    $('take-time').textContent = player.id + ' ' + (review.frame / (player.fps * player.step)).toFixed(2) + ' / ' +
      (player.takeFrames / (player.fps * player.step)).toFixed(2) + ' s';
    const take = takes.find(t => t.id === player.id);
    if (take) drawTimeline(take);
  }
  function pause() {
    review.playing = false;
    $('take-play').textContent = 'Play';
  }
  function play() {
    if (!player) return;
    if (review.index >= player.poses - 1) show(0);
    review.playing = true;
    $('take-play').textContent = 'Pause';
    startTime = performance.now();
    startIndex = review.index;
    requestAnimationFrame(tick);
  }
  function tick(now) {
    if (!review.playing || !player) return;
    const index = startIndex + Math.floor((now - startTime) / 1000 * player.fps);
    if (index >= player.poses) { show(player.poses - 1); pause(); return; }
    if (index !== review.index) show(index);
    requestAnimationFrame(tick);
  }
  async function open(id, frame, andPlay) {
    pause();
    if (!player || player.id !== id) {
      $('take-time').textContent = 'reading ' + id + '...';
      let r;
      try { r = await kinedexApi.get('api/show/take/poses?id=' + encodeURIComponent(id)); } catch (e) {
        $('take-time').textContent = id + ': ' + e.message;
        return;
      }
      const joints = new Float32Array(r.values.length);
      for (let i = 0; i < r.values.length; ++i) joints[i] = r.values[i] * r.scale;
      const before = player && takes.find(t => t.id === player.id);
      player = { id, fps: r.fps, step: r.step, poses: r.poses, takeFrames: r.take_frames, joints };
      if (before) drawTimeline(before);  // its playhead goes
      view.skeleton = new SkeletonView($('take-skeleton'));  // fitted to this take's body
      review.take = id;
      review.poses = r.poses;
      $('take-scrub').max = Math.max(0, r.poses - 1);
      $('take-scrub').disabled = $('take-play').disabled = false;
    }
    show(Math.floor(frame / player.step));
    if (andPlay) play();
  }

  $('take-play').addEventListener('click', () => (review.playing ? pause() : play()));
  $('take-scrub').addEventListener('input', () => { pause(); show(+$('take-scrub').value); });

  function onTakes(listed) {
    takes = listed;
    if (player && !takes.some(t => t.id === player.id)) {  // deleted
      pause();
      player = null;
      review.take = null;
      $('take-scrub').disabled = $('take-play').disabled = true;
      $('take-time').textContent = 'choose a take below';
    }
    drawTakes();
    askMarks();
  }
  // Any change to the show may be a pattern learned again under its name: every mark is
  // asked for again.
  function onShow(state) {
    patterns = state.patterns.filter(p => p.loaded).map(p => ({ name: p.name, sensitivity: p.sensitivity }));
    for (const name of [...dragged.keys()]) {
      const p = patterns.find(q => q.name === name);
      if (!p || Math.abs(p.sensitivity - dragged.get(name)) < 5e-4) dragged.delete(name);  // set: the slider rests
    }
    cache.clear();
    drawLegend();
    drawTakes();
    askMarks();
  }
  document.addEventListener('kinedex-takes', e => onTakes(e.detail));
  document.addEventListener('kinedex-show', e => onShow(e.detail));
  // show.js may have drawn the show and its takes before this file ran (its event stream's
  // hello can be handled while the page still loads this script): start from what it holds.
  if (window.kinedex.show) onShow(window.kinedex.show);
  if (window.kinedex.takes) onTakes(window.kinedex.takes);
  // A sensitivity slider of the patterns' table (show.js), while it is dragged.
  document.addEventListener('input', e => {
    const slider = e.target;
    if (!(slider instanceof HTMLInputElement) || slider.type !== 'range' || !slider.closest('#patterns')) return;
    const row = slider.closest('tr[data-pattern]');
    if (!row) return;
    dragged.set(row.dataset.pattern, +(2 ** slider.value).toFixed(3));
    drawLegend();
    clearTimeout(dragTimer);
    dragTimer = setTimeout(() => { takes.forEach(drawTimeline); askMarks(); }, DRAG_WAIT_MS);
  });
})();
