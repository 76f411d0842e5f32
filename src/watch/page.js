// ovoid watch: the page. It gets the state from /events (Server-Sent
// Events; /state once at the start), shows frame N from /frame/N.svg (the
// SVG `ovoid render` writes) and its pen-up travel from /frame/N.json.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);
const query = new URLSearchParams(location.search);

let state = null;      // the last state the server sent
let pos = 0;           // the frame shown: its place in state.frames
let playing = false;
let timer = null;
let shown = null;      // "version/index" of the frame on the stage
let asked = 0;         // the latest frame request (older answers are dropped)
const cache = new Map(); // "version/index" -> {svg, travel}

function mm(v) {
  return v >= 1000 ? (v / 1000).toFixed(2) + ' m' : Math.round(v) + ' mm';
}

function clock(seconds) {
  const t = Math.max(0, Math.round(seconds));
  const h = Math.floor(t / 3600), m = Math.floor(t / 60) % 60, s = t % 60;
  const two = (n) => String(n).padStart(2, '0');
  return h > 0 ? `${h}:${two(m)}:${two(s)}` : `${m}:${two(s)}`;
}

function setStatus(text, kind) {
  const el = $('status');
  el.textContent = text;
  el.className = 'status ' + (kind || '');
}

function frames() {
  return state ? state.frames : [];
}

// A new state: keep the frame the page was on (by its number in the deck).
function apply(s) {
  const was = frames()[pos];
  const oldVersion = state ? state.version : null;
  state = s;
  document.body.dataset.version = String(s.version);
  document.body.dataset.errors = String(s.errors.length);
  $('deck').textContent = s.deck + (s.device ? ' — ' + s.device : '');
  const fs = frames();
  if (was) {
    const same = fs.findIndex((f) => f.index === was.index);
    pos = same >= 0 ? same : Math.min(pos, Math.max(fs.length - 1, 0));
  } else if (query.has('frame')) {
    const wanted = Number(query.get('frame'));
    const at = fs.findIndex((f) => f.index === wanted);
    pos = at >= 0 ? at : 0;
  }
  if (oldVersion !== s.version) {
    cache.clear();
  }
  $('scrub').max = String(Math.max(fs.length - 1, 0));
  $('frame-count').textContent = String(fs.length);
  if (s.building) {
    setStatus('drawing…', 'busy');
  } else if (s.errors.length) {
    setStatus('the deck has errors', 'down');
  } else {
    setStatus('live: follows ' + s.files.length + ' file(s)', 'live');
  }
  showErrors(s.errors);
  $('kept').textContent = s.version > 0
    ? '(the last good frames are shown below)'
    : '(no frame has been drawn yet)';
  showTotals();
  snap();
  if (!$('sheet').hidden && oldVersion !== s.version) {
    buildSheet();
  }
  showFrame();
}

function showErrors(problems) {
  const box = $('problems');
  box.replaceChildren();
  $('errors').hidden = problems.length === 0;
  for (const p of problems) {
    const div = document.createElement('div');
    div.className = 'problem';
    const where = document.createElement('span');
    where.className = 'where';
    where.textContent = p.file ? (p.line ? `${p.file}:${p.line}:${p.col}` : p.file) : 'error';
    const msg = document.createElement('span');
    msg.className = 'message';
    msg.textContent = ': ' + p.message;
    div.append(where, msg);
    if (p.help) {
      const help = document.createElement('div');
      help.className = 'help';
      help.textContent = 'help: ' + p.help;
      div.append(help);
    }
    if (p.source !== null && p.source !== undefined) {
      div.append(sourceLine(p));
    }
    box.append(div);
  }
}

// The line with the word at the error's column marked.
function sourceLine(p) {
  const pre = document.createElement('pre');
  pre.className = 'source';
  const ln = document.createElement('span');
  ln.className = 'ln';
  ln.textContent = `${p.line} | `;
  const chars = Array.from(p.source);
  const start = Math.min(Math.max(p.col - 1, 0), chars.length);
  let end = start;
  while (end < chars.length && !/\s/.test(chars[end])) end++;
  if (end === start) end = Math.min(start + 1, chars.length);
  const mark = document.createElement('mark');
  mark.textContent = chars.slice(start, end).join('') || ' ';
  pre.append(ln, chars.slice(0, start).join(''), mark, chars.slice(end).join(''));
  return pre;
}

function showTotals() {
  const s = state;
  const t = s.totals;
  const timed = t.time_s !== null && t.time_s !== undefined;
  for (const id of ['time-head', 'f-time', 't-time']) $(id).hidden = !timed;
  $('t-lines').textContent = String(t.lines);
  $('t-down').textContent = mm(t.pen_down_mm);
  $('t-up').textContent = mm(t.pen_up_mm);
  $('t-time').textContent = timed ? clock(t.time_s) : '';
  $('all-frames').textContent = `all ${t.frames} frames`;
  const notes = [];
  notes.push(`${s.paper.name} paper, ${s.paper.width} × ${s.paper.height} mm`);
  if (s.clip) notes.push(`${s.device}'s hard-clip area dashed in blue`);
  if (s.elapsed_ms !== null) notes.push(`drawn in ${Math.round(s.elapsed_ms)} ms`);
  for (const w of s.warnings) notes.push('warning: ' + w);
  $('notes').textContent = notes.join(' · ');
}

function showFrameNumbers(f) {
  $('scrub').value = String(pos);
  $('frame-number').textContent = f ? String(f.index) : '–';
  $('this-frame').textContent = f ? `frame ${f.index}` : 'this frame';
  $('f-lines').textContent = f ? String(f.lines) : '–';
  $('f-down').textContent = f ? mm(f.pen_down_mm) : '–';
  $('f-up').textContent = f ? mm(f.pen_up_mm) : '–';
  $('f-time').textContent = f && f.time_s !== null ? clock(f.time_s) : '';
  for (const fig of $('sheet').children) {
    fig.classList.toggle('current', fig.dataset.index === String(f && f.index));
  }
}

async function load(version, index) {
  const key = `${version}/${index}`;
  if (cache.has(key)) return cache.get(key);
  const [svg, travel] = await Promise.all([
    fetch(`/frame/${index}.svg?v=${version}`).then((r) => (r.ok ? r.text() : Promise.reject(new Error(r.status)))),
    fetch(`/frame/${index}.json?v=${version}`).then((r) => (r.ok ? r.json() : Promise.reject(new Error(r.status)))),
  ]);
  const got = { svg, travel };
  cache.set(key, got);
  return got;
}

async function showFrame() {
  const f = frames()[pos];
  showFrameNumbers(f);
  if (!f) return;
  const version = state.version;
  const key = `${version}/${f.index}`;
  const travelOn = $('travel').checked;
  const actual = $('actual').checked;
  const look = `${key}/${travelOn}/${actual}`;
  if (shown === look) return;
  const ticket = ++asked;
  let got;
  try {
    got = await load(version, f.index);
  } catch (e) {
    return; // a newer state is on its way
  }
  if (ticket !== asked) return;
  const doc = new DOMParser().parseFromString(got.svg, 'image/svg+xml');
  const svg = document.importNode(doc.documentElement, true);
  decorate(svg, got.travel, travelOn);
  const stage = $('stage');
  stage.className = actual ? 'actual' : 'fit';
  if (actual) {
    // One CSS pixel a 96th of an inch, rounded to whole pixels as
    // `ovoid preview` rounds its picture.
    svg.style.width = Math.round((state.paper.width * 96) / 25.4) + 'px';
    svg.style.height = Math.round((state.paper.height * 96) / 25.4) + 'px';
  } else {
    svg.removeAttribute('width');
    svg.removeAttribute('height');
  }
  stage.replaceChildren(svg);
  snap();
  stage.dataset.frame = String(f.index);
  stage.dataset.version = String(version);
  shown = look;
}

// At actual size the paper starts on a whole pixel, so that the lines fall
// on the pixel grid as they do in `ovoid preview`'s picture.
function snap() {
  const svg = $('stage').querySelector('svg');
  if (!svg) return;
  svg.style.marginTop = '0px';
  svg.style.marginLeft = '0px';
  if (!$('actual').checked) return;
  const r = svg.getBoundingClientRect();
  const top = r.top + window.scrollY, left = r.left + window.scrollX;
  svg.style.marginTop = (Math.ceil(top) - top) + 'px';
  svg.style.marginLeft = (Math.ceil(left) - left) + 'px';
}

function el(name, attrs) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

// The paper's edge (as `ovoid preview` draws it), the device's hard-clip
// area, and the travel overlay, drawn over the frame's own SVG.
function decorate(svg, travel, travelOn) {
  const p = state.paper;
  svg.insertBefore(el('rect', { x: 0, y: 0, width: p.width, height: p.height, fill: 'none', stroke: '#bbbbbb', 'stroke-width': 0.15 }), svg.firstChild);
  if (state.clip) {
    const [x, y, w, h] = state.clip;
    svg.append(el('rect', { x, y, width: w, height: h, fill: 'none', stroke: '#3a8ee6', 'stroke-width': 0.3, 'stroke-dasharray': '2 1.5', class: 'clip' }));
  }
  if (!travelOn) return;
  const g = el('g', { class: 'travel', fill: 'none', stroke: '#d62020', 'stroke-width': 0.18, 'stroke-dasharray': '1.2 0.75', 'stroke-linecap': 'round' });
  for (const [[x1, y1], [x2, y2]] of travel.moves) {
    g.append(el('line', { x1, y1, x2, y2 }));
  }
  const order = el('g', { class: 'order', fill: '#1f5fd0', 'font-size': 2.5, 'font-family': 'sans-serif' });
  travel.starts.forEach(([x, y], i) => {
    const t = el('text', { x: x + 0.6, y: y - 0.6 });
    t.textContent = String(i + 1);
    order.append(t);
  });
  svg.append(g, order);
}

function buildSheet() {
  const sheet = $('sheet');
  sheet.replaceChildren();
  const version = state.version;
  for (const [i, f] of frames().entries()) {
    const fig = document.createElement('figure');
    fig.dataset.index = String(f.index);
    const img = document.createElement('img');
    img.alt = `frame ${f.index}`;
    img.loading = 'lazy';
    img.src = `/frame/${f.index}.svg?v=${version}`;
    const cap = document.createElement('figcaption');
    cap.textContent = String(f.index);
    fig.append(img, cap);
    fig.addEventListener('click', () => {
      pos = i;
      $('sheet-view').checked = false;
      setView();
    });
    sheet.append(fig);
  }
}

function setView() {
  const sheetOn = $('sheet-view').checked;
  $('sheet').hidden = !sheetOn;
  $('stage').hidden = sheetOn;
  if (sheetOn && state) buildSheet();
  shown = null;
  showFrame();
}

function step(by) {
  const n = frames().length;
  if (n === 0) return;
  pos = (pos + by + n) % n;
  showFrame();
}

function fps() {
  const v = Number($('fps').value);
  return Number.isFinite(v) && v >= 1 ? Math.min(v, 60) : 12;
}

function setPlaying(on) {
  playing = on;
  $('play').textContent = on ? '❚❚ pause' : '▶ play';
  clearInterval(timer);
  timer = on ? setInterval(() => step(1), 1000 / fps()) : null;
}

function connect() {
  const events = new EventSource('/events');
  events.addEventListener('state', (e) => apply(JSON.parse(e.data)));
  events.addEventListener('error', () => setStatus('reconnecting…', 'down'));
}

$('play').addEventListener('click', () => setPlaying(!playing));
$('scrub').addEventListener('input', () => {
  pos = Number($('scrub').value);
  showFrame();
});
$('fps').addEventListener('change', () => playing && setPlaying(true));
$('sheet-view').addEventListener('change', setView);
$('travel').addEventListener('change', () => showFrame());
$('actual').addEventListener('change', () => showFrame());
window.addEventListener('resize', snap);
document.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type === 'number') return;
  if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
  if (e.key === 'ArrowRight') step(1);
  if (e.key === 'ArrowLeft') step(-1);
});
if (query.get('travel') === '1') $('travel').checked = true;
if (query.get('actual') === '1') $('actual').checked = true;
if (query.get('sheet') === '1') $('sheet-view').checked = true;
setView();
connect();
