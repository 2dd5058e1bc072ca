// The page of `talkhead serve`: animate a recording (POST /v1/animate) and talk to the face
// live (WebSocket /v1/stream). Plain ES module, no dependencies; the server's JSON is the only
// source of sizes, methods and samples.

const FPS = 25;
const DEFAULT_FRAME = { width: 360, height: 288 };
const MAX_BUSY_RETRIES = 5;                 // 503 answers retried, each after its Retry-After
const LIVE_CLOSE_TIMEOUT_MS = 15000;        // after {"end": true}, the server's last frames

// What the browser test reads; updated as the page works.
const page = { framesShown: 0, liveFrames: 0, lastError: null };
window.talkheadPage = page;

const $ = (id) => document.getElementById(id);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// ---------------------------------------------------------------- status line

function showStatus(text, kind = 'info') {
  const el = $('status');
  el.textContent = text;
  el.className = `status ${kind}`;
}

function showError(error) {
  const message = error instanceof Error ? error.message : String(error);
  page.lastError = message;
  showStatus(message, 'error');
}

// ---------------------------------------------------------------- server access

// A token from the fragment (#token=T): fragments never reach server logs or Referer headers.
const token = new URLSearchParams(location.hash.slice(1)).get('token');

function authHeaders(extra = {}) {
  return token ? { ...extra, Authorization: `Bearer ${token}` } : extra;
}

function apiUrl(path, query = {}) {
  const url = new URL(path, document.baseURI);   // relative: the page may sit under a prefix
  for (const [k, v] of Object.entries(query)) {
    if (v !== undefined && v !== null && v !== '') url.searchParams.set(k, v);
  }
  return url;
}

// The server's own words for a failure: {"error": "..."} when it sent JSON, else the status.
async function errorMessage(res) {
  const text = await res.text().catch(() => '');
  const hint = res.status === 401 && !token ? ' (open the page as …/#token=YOUR_TOKEN)' : '';
  try {
    const json = JSON.parse(text);
    if (json && json.error) return `${json.error} (HTTP ${res.status})${hint}`;
  } catch (_) { /* not JSON: fall through */ }
  return `HTTP ${res.status} ${res.statusText}${text ? `: ${text.slice(0, 200)}` : ''}${hint}`;
}

function retryAfterMs(res) {
  const value = res.headers.get('Retry-After');
  const seconds = Number(value);
  const ms = Number.isFinite(seconds) ? seconds * 1000 : Date.parse(value) - Date.now();
  return Math.min(10000, Math.max(500, Number.isFinite(ms) ? ms : 1000));
}

// fetch with the token, retrying while the server says it is busy; a Response that is ok, or
// an Error carrying the server's message.
async function request(path, { method = 'GET', query = {}, body = null } = {}) {
  const headers = authHeaders(body ? { 'Content-Type': 'application/octet-stream' } : {});
  for (let attempt = 0; ; attempt++) {
    let res;
    try {
      res = await fetch(apiUrl(path, query), { method, headers, body });
    } catch (e) {
      throw new Error(`The server cannot be reached (${e.message})`);
    }
    if (res.ok) return res;
    if (res.status === 503 && attempt < MAX_BUSY_RETRIES) {
      const wait = retryAfterMs(res);
      showStatus(`The server is busy; trying again in ${Math.round(wait / 1000)} s…`, 'busy');
      await sleep(wait);
      continue;
    }
    throw new Error(await errorMessage(res));
  }
}

const getJson = async (path) => (await request(path)).json();

// ---------------------------------------------------------------- face drawing

// dlib's 68 points, part by part; closed parts are polygons.
const FACE_PARTS = [
  { from: 0, to: 16 },                    // jaw
  { from: 17, to: 21 }, { from: 22, to: 26 },  // brows
  { from: 27, to: 30 }, { from: 31, to: 35 },  // nose bridge, nostrils
  { from: 36, to: 41, closed: true }, { from: 42, to: 47, closed: true },  // eyes
  { from: 48, to: 59, closed: true, fill: '#c8474f' },  // outer lip
  { from: 60, to: 67, closed: true, fill: '#2a0c10' },  // inner lip: the mouth's opening
];

// Landmarks by dlib number: a frame may carry fewer than 68, in the order of landmark_ids.
function pointsById(landmarks, ids) {
  const points = new Map();
  landmarks.forEach((p, i) => points.set(ids ? ids[i] : i, p));
  return points;
}

// The present points of a part, in order, split where a point is missing.
function runsOf(part, points) {
  const runs = [[]];
  for (let id = part.from; id <= part.to; id++) {
    const p = points.get(id);
    if (p) runs[runs.length - 1].push(p);
    else if (runs[runs.length - 1].length) runs.push([]);
  }
  return runs.filter((r) => r.length > 0);
}

function tracePath(ctx, run, close) {
  ctx.beginPath();
  run.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  if (close) ctx.closePath();
}

function drawPart(ctx, part, points) {
  const runs = runsOf(part, points);
  const whole = runs.length === 1 && runs[0].length === part.to - part.from + 1;
  for (const run of runs) {
    tracePath(ctx, run, part.closed && whole);
    if (part.fill && run.length >= 3) {
      ctx.fillStyle = part.fill;
      ctx.fill();
    }
    ctx.stroke();
    if (run.length === 1) ctx.fillRect(run[0][0] - 1, run[0][1] - 1, 2, 2);
  }
}

// The face on `canvas`, whose pixels are the model frame's (landmark coordinates).
function drawFace(canvas, landmarks, ids, frame = DEFAULT_FRAME) {
  if (canvas.width !== frame.width || canvas.height !== frame.height) {
    canvas.width = frame.width;
    canvas.height = frame.height;
  }
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#f3efe8';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!landmarks || landmarks.length === 0) return;
  ctx.lineWidth = Math.max(1, frame.width / 300);
  ctx.lineJoin = 'round';
  ctx.strokeStyle = '#3b3f46';
  const points = pointsById(landmarks, ids);
  for (const part of FACE_PARTS) drawPart(ctx, part, points);
}

// ---------------------------------------------------------------- cue timeline

const CUE_COLOURS = {
  A: '#5b6c8f', B: '#7fa6c9', C: '#f2b84b', D: '#e0703a', E: '#a77fc9',
  F: '#c95f9a', G: '#6fbf73', H: '#4bb5b0', X: '#c9c4bb',
};

// One block per mouth cue over the sentence, its shape letter inside, and a playhead.
class CueTimeline {
  constructor(canvas, onSeek) {
    this.canvas = canvas;
    this.cues = [];
    this.duration = 0;
    this.time = 0;
    canvas.addEventListener('click', (e) => {
      if (!this.duration) return;
      const rect = canvas.getBoundingClientRect();
      onSeek(((e.clientX - rect.left) / rect.width) * this.duration);
    });
  }

  set(cues, duration) {
    this.cues = cues || [];
    this.duration = duration;
    this.time = 0;
    this.draw();
  }

  setTime(t) {
    this.time = t;
    this.draw();
  }

  // The canvas is sized to its box in device pixels, so the letters stay sharp.
  fitToBox() {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.canvas.clientHeight * ratio));
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
  }

  draw() {
    this.fitToBox();
    const { width, height } = this.canvas;
    const ctx = this.canvas.getContext('2d');
    ctx.clearRect(0, 0, width, height);
    if (!this.duration) return;
    const x = (t) => (Math.min(Math.max(t, 0), this.duration) / this.duration) * width;
    ctx.font = `${Math.round(height * 0.4)}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    this.cues.forEach((cue, i) => {
      const end = i + 1 < this.cues.length ? this.cues[i + 1].t : this.duration;
      const x0 = x(cue.t), x1 = x(end);
      ctx.fillStyle = CUE_COLOURS[cue.shape] || '#999';
      ctx.fillRect(x0, 0, Math.max(1, x1 - x0 - 1), height);
      if (x1 - x0 > height * 0.35) {
        ctx.fillStyle = '#1b1d21';
        ctx.fillText(cue.shape, (x0 + x1) / 2, height / 2);
      }
    });
    ctx.fillStyle = '#d11';
    ctx.fillRect(x(this.time) - 1, 0, 2 * (window.devicePixelRatio || 1), height);
  }
}

// ---------------------------------------------------------------- animate panel

const EXPORT_SUFFIX = {
  mp4: '.mp4', frames: '.frames.json', tsv: '.tsv', json: '.cues.json', xml: '.xml',
  dat: '.dat', ovr: '.visemes.json', mouth: '.mouth.json',
};

const animate = {
  sample: null,           // {name, transcript, bytes} of the chosen corpus sentence
  results: new Map(),     // format -> Blob, for the inputs of resultsKey
  resultsKey: '',
  frames: null,           // the frames JSON shown
  shownFrame: -1,
  videoUrl: null,
  timeline: null,
};

let server = { frame: DEFAULT_FRAME, landmark_ids: null, stream: false, samples: [] };

// The media to send: the chosen file if any, else the chosen sample; read at the moment of
// use so a click right after choosing a file cannot race its reading.
async function currentSource() {
  const file = $('media-file').files[0];
  if (file) {
    const key = `file:${file.name}:${file.size}:${file.lastModified}`;
    return { name: file.name, key, bytes: await file.arrayBuffer() };
  }
  const sample = animate.sample;
  if (sample) return { name: `${sample.name}.mpg`, key: `sample:${sample.name}`, bytes: sample.bytes };
  return null;
}

// Said before the upload rather than after it: the server refuses bodies over its limit.
function tooLarge(source) {
  const limit = server.max_body_bytes;
  if (!limit || source.bytes.byteLength <= limit) return null;
  const mb = (n) => (n / 1048576).toFixed(1);
  return `${source.name} is ${mb(source.bytes.byteLength)} MB; the server takes at most ${mb(limit)} MB`;
}

function requestOptions(source, format) {
  return {
    method: 'POST',
    body: source.bytes,
    query: {
      format,
      transcript: $('transcript').value.trim(),
      method: $('method-select').value,
      name: source.name,
      cues: $('model-cues').checked ? 'model' : '',
    },
  };
}

// An answer is reused while the media, transcript, method and cue choice are the same.
async function fetchFormat(source, format) {
  const options = requestOptions(source, format);
  const key = JSON.stringify([source.key, options.query.transcript, options.query.method, options.query.cues]);
  if (key !== animate.resultsKey) {
    animate.results.clear();
    animate.resultsKey = key;
  }
  if (!animate.results.has(format)) {
    const blob = await (await request('v1/animate', options)).blob();
    if (animate.resultsKey === key) animate.results.set(format, blob);
    return blob;
  }
  return animate.results.get(format);
}

// Requests in flight; the buttons wait for all of them.
let busyCount = 0;

function setBusy(delta) {
  busyCount += delta;
  const disabled = busyCount > 0 || !hasSource();
  $('animate-button').disabled = disabled;
  for (const b of document.querySelectorAll('button.export')) b.disabled = disabled;
}

const hasSource = () => $('media-file').files.length > 0 || animate.sample !== null;

function resetResult() {
  $('frame-count').textContent = '–';
  $('method-info').textContent = '';
  page.framesShown = 0;
  animate.frames = null;
}

async function onAnimate(event) {
  event.preventDefault();
  page.lastError = null;
  const source = await currentSource();
  if (!source) return showError('Choose a file or a corpus sentence first');
  if (tooLarge(source)) return showError(tooLarge(source));
  setBusy(+1);
  resetResult();
  showStatus(`Animating ${source.name}…`, 'busy');
  // Both answers are asked for at once; the frames come back first and are shown at once.
  const video = fetchFormat(source, 'mp4');
  video.catch(() => {});   // its failure is reported below, if the frames succeeded
  try {
    showFrames(JSON.parse(await (await fetchFormat(source, 'frames')).text()));
    showVideo(await video);
    showStatus(statusAfterAnimate(animate.frames), 'ok');
  } catch (e) {
    showError(e);
  } finally {
    setBusy(-1);
  }
}

function statusAfterAnimate(frames) {
  const warnings = frames.warnings || [];
  return warnings.length ? `Done, with warnings: ${warnings.join('; ')}` : `Done: ${frames.frames} frames`;
}

function showFrames(frames) {
  animate.frames = frames;
  animate.shownFrame = -1;
  $('frame-count').textContent = String(frames.frames);
  page.framesShown = frames.frames;
  const labels = frames.labels === 'aligned' ? 'phones aligned to the transcript' : 'phones recognised';
  $('method-info').textContent = `· method ${frames.method} (chosen by ${frames.method_chosen_by}) · ${labels}`;
  animate.timeline.set(frames.cues, frames.frames / (frames.fps || FPS));
  showFrameAt(0);
}

function frameSizeOf(frames) {
  return frames.width && frames.height ? { width: frames.width, height: frames.height } : server.frame;
}

// The landmarks of the frame on screen at time t (frame = floor(t * fps)).
function showFrameAt(t) {
  const frames = animate.frames;
  if (!frames || !frames.data || frames.data.length === 0) return;
  const index = Math.min(frames.data.length - 1, Math.max(0, Math.floor(t * (frames.fps || FPS) + 1e-6)));
  if (index === animate.shownFrame) return;
  animate.shownFrame = index;
  const frame = frames.data[index];
  drawFace($('face-canvas'), frame.landmarks, frames.landmark_ids || server.landmark_ids, frameSizeOf(frames));
  $('face-frame').textContent = `frame ${frame.frame}, cue ${frame.cue || '–'}`;
}

function showVideo(blob) {
  const video = $('result-video');
  if (animate.videoUrl) URL.revokeObjectURL(animate.videoUrl);
  animate.videoUrl = URL.createObjectURL(blob);
  video.src = animate.videoUrl;
}

// Face and playhead follow the video: every animation frame while it plays, and on seeks.
function followVideo() {
  const video = $('result-video');
  const sync = () => {
    showFrameAt(video.currentTime);
    animate.timeline.setTime(video.currentTime);
  };
  const loop = () => {
    sync();
    if (!video.paused && !video.ended) requestAnimationFrame(loop);
  };
  video.addEventListener('play', () => requestAnimationFrame(loop));
  for (const type of ['seeked', 'timeupdate', 'loadedmetadata']) video.addEventListener(type, sync);
}

// bbaf2n.mpg -> bbaf2n.tsv, bbaf2n.cues.json, bbaf2n.mp4...
function fileNameFor(source, format) {
  return source.name.replace(/\.[^.]*$/, '') + EXPORT_SUFFIX[format];
}

function saveBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);  // the download has started by then
}

async function onExport(format) {
  page.lastError = null;
  const source = await currentSource();
  if (!source) return showError('Choose a file or a corpus sentence first');
  if (tooLarge(source)) return showError(tooLarge(source));
  setBusy(+1);
  showStatus(`Making ${format} for ${source.name}…`, 'busy');
  try {
    saveBlob(await fetchFormat(source, format), fileNameFor(source, format));
    showStatus(`Downloaded ${format}`, 'ok');
  } catch (e) {
    showError(e);
  } finally {
    setBusy(-1);
  }
}

async function onSampleChosen() {
  const name = $('sample-select').value;
  const previous = animate.sample;
  animate.sample = null;
  if (previous && $('transcript').value === previous.transcript) $('transcript').value = '';
  if (name) {
    $('media-file').value = '';
    page.lastError = null;
    try {
      showStatus(`Fetching ${name}…`, 'busy');
      const bytes = await (await request(`v1/samples/${encodeURIComponent(name)}`)).arrayBuffer();
      if ($('sample-select').value !== name) return;  // another was chosen meanwhile
      const { transcript } = server.samples.find((s) => s.name === name);
      animate.sample = { name, transcript, bytes };
      $('transcript').value = transcript;
      showStatus(`${name}: ${transcript}`, 'ok');
    } catch (e) {
      showError(e);
    }
  }
  setBusy(0);
}

function onFileChosen() {
  if ($('media-file').files.length === 0) return setBusy(0);
  if (animate.sample) {
    if ($('transcript').value === animate.sample.transcript) $('transcript').value = '';
    animate.sample = null;
    $('sample-select').value = '';
  }
  setBusy(0);
}

// ---------------------------------------------------------------- live panel

function streamUrl() {
  const url = apiUrl('v1/stream', { method: 'dnn-stream', token });  // no headers on WebSockets
  url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
  return url;
}

function waitForOpen(ws) {
  return new Promise((resolve, reject) => {
    ws.addEventListener('open', resolve, { once: true });
    // A refused upgrade reaches the page as code 1006 without the server's words; say what
    // it usually means (a busy server: too many live streams, or stopping).
    const why = (e) => e.reason || 'is the server at its limit of live streams?';
    const refused = (e) => new Error(`The live stream was refused (code ${e.code}: ${why(e)})`);
    ws.addEventListener('close', (e) => reject(refused(e)), { once: true });
  });
}

// The browser's call processing (noise suppression, gain control, echo cancelling) reshapes the
// spectrum the model's MFCC were trained on; the page plays nothing back, so none is needed.
const VOICE_AS_RECORDED = { echoCancellation: false, noiseSuppression: false, autoGainControl: false };

// Microphone -> worklet (16 kHz s16le chunks) -> WebSocket; frames come back one per 40 ms.
class LiveSession {
  constructor(onFrame, onClosed) {
    this.onFrame = onFrame;
    this.onClosed = onClosed;
    this.closed = new Promise((resolve) => { this.resolveClosed = resolve; });
  }

  async start() {
    this.mic = await navigator.mediaDevices.getUserMedia({ audio: VOICE_AS_RECORDED });
    this.audio = new AudioContext();   // the device's own rate: the worklet resamples
    await this.audio.audioWorklet.addModule('pcm-worklet.js');
    this.ws = new WebSocket(streamUrl());
    this.ws.binaryType = 'arraybuffer';
    this.ws.addEventListener('message', (e) => this.onMessage(e));
    this.ws.addEventListener('close', (e) => this.onClose(e));
    await waitForOpen(this.ws);
    this.opened = true;
    await this.connectMicrophone();
  }

  connectMicrophone() {
    this.node = new AudioWorkletNode(this.audio, 'pcm-16k', {
      numberOfInputs: 1, numberOfOutputs: 1, outputChannelCount: [1],
      processorOptions: { targetRate: 16000, chunkMs: 20 },
    });
    this.node.port.onmessage = (e) => this.onPcm(e.data);
    this.source = this.audio.createMediaStreamSource(this.mic);
    this.source.connect(this.node);
    this.node.connect(this.audio.destination);  // silent; connected so that it is pulled
    return this.audio.resume();
  }

  onPcm(data) {
    if (data === 'flushed') return this.resolveFlushed?.();
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(data);
  }

  onMessage(event) {
    if (typeof event.data !== 'string') return;
    let message;
    try {
      message = JSON.parse(event.data);
    } catch (_) {
      return;  // not a frame; the server's verdict comes with the close
    }
    if (Array.isArray(message.landmarks)) this.onFrame(message);
  }

  // A socket that never opened is reported by start(), not as a session that ended.
  onClose(event) {
    this.releaseAudio();
    this.resolveClosed(event);
    if (this.opened) this.onClosed(event);
  }

  // The last samples held by the worklet go out before {"end": true}; then the server sends
  // its last frames and closes.
  async stop() {
    if (this.ws.readyState !== WebSocket.OPEN) return this.closed;
    this.source?.disconnect();
    if (this.node) {
      const flushed = new Promise((resolve) => { this.resolveFlushed = resolve; });
      this.node.port.postMessage('flush');
      await Promise.race([flushed, sleep(1000)]);
    }
    this.ws.send(JSON.stringify({ end: true }));
    const timeout = sleep(LIVE_CLOSE_TIMEOUT_MS).then(() => this.ws.close(1000, 'no answer to end'));
    await Promise.race([this.closed, timeout]);
    return this.closed;
  }

  releaseAudio() {
    this.node?.port.postMessage('stop');
    this.source?.disconnect();
    this.node?.disconnect();
    for (const track of this.mic?.getTracks() || []) track.stop();
    if (this.audio && this.audio.state !== 'closed') this.audio.close();
  }

  abort() {
    if (this.ws && this.ws.readyState <= WebSocket.OPEN) this.ws.close();
    this.releaseAudio();
  }
}

let live = null;

function setLiveButton(text, disabled = false) {
  $('live-button').textContent = text;
  $('live-button').disabled = disabled;
}

function showLiveFrame(message) {
  page.liveFrames += 1;
  drawFace($('live-canvas'), message.landmarks, message.landmark_ids || server.landmark_ids, server.frame);
  $('live-frames').textContent = String(page.liveFrames);
  const processing = Number(message.processing_ms);
  $('live-latency').textContent = `latency ${Math.round(message.latency_ms)} ms` +
    (Number.isFinite(processing) ? ` + ${processing.toFixed(1)} ms processing` : '');
  $('live-cue').textContent = message.cue || '–';
}

function onLiveClosed(event) {
  live = null;
  setLiveButton('Start live', !server.stream);
  if (event.code === 1000) showStatus(`Live stream ended: ${page.liveFrames} frames`, 'ok');
  else showError(`The live stream closed (code ${event.code})${event.reason ? `: ${event.reason}` : ''}`);
}

async function onLiveButton() {
  if (live) {
    setLiveButton('Stopping…', true);
    await live.stop();
    return;
  }
  page.lastError = null;
  page.liveFrames = 0;
  $('live-frames').textContent = '0';
  setLiveButton('Starting…', true);
  live = new LiveSession(showLiveFrame, onLiveClosed);
  try {
    await live.start();
    setLiveButton('Stop live');
    showStatus('Live: speak now', 'ok');
  } catch (e) {
    live?.abort();
    live = null;
    setLiveButton('Start live', !server.stream);
    showError(e.name === 'NotAllowedError' ? 'The microphone was not allowed' : e);
  }
}

// ---------------------------------------------------------------- start-up

function fillMethods(methods) {
  const select = $('method-select');
  const summaries = new Map((methods.types || []).map((t) => [t.name, t.summary]));
  for (const name of methods.methods || []) {
    const option = new Option(name, name);
    if (summaries.get(name)) option.title = summaries.get(name);
    select.append(option);
  }
  const defaults = [methods.default_aligned, methods.default_recognised].filter(Boolean);
  if (defaults.length) {
    select.options[0].title = `with a transcript: ${defaults[0]}; without: ${defaults[1] || defaults[0]}`;
  }
}

function fillSamples(samples) {
  server.samples = samples.samples || [];
  if (samples.attribution) $('attribution').textContent = samples.attribution;
  const select = $('sample-select');
  for (const s of server.samples) select.append(new Option(`${s.name}: ${s.transcript}`, s.name));
  $('sample-row').hidden = server.samples.length === 0;
}

function showHealth(health) {
  server = { ...server, ...health, frame: health.frame || DEFAULT_FRAME };
  const { width, height } = server.frame;
  const liveNote = health.stream ? 'available' : 'not available (the model has no dnn-stream)';
  $('server-info').textContent = `talkhead ${health.version} · model frame ${width}×${height} · live ${liveNote}`;
  setLiveButton('Start live', !health.stream);
  drawFace($('face-canvas'), null, null, server.frame);
  drawFace($('live-canvas'), null, null, server.frame);
}

function wireEvents() {
  $('animate-form').addEventListener('submit', onAnimate);
  $('media-file').addEventListener('change', onFileChosen);
  $('sample-select').addEventListener('change', onSampleChosen);
  $('live-button').addEventListener('click', onLiveButton);
  for (const b of document.querySelectorAll('button.export')) {
    b.addEventListener('click', () => onExport(b.dataset.format));
  }
  animate.timeline = new CueTimeline($('cue-timeline'), (t) => { $('result-video').currentTime = t; });
  followVideo();
  window.addEventListener('resize', () => animate.timeline.draw());
  window.addEventListener('pagehide', () => live?.abort());
  window.addEventListener('hashchange', () => location.reload());  // a new #token=
}

async function init() {
  wireEvents();
  try {
    showHealth(await getJson('v1/health'));
    // Either may fail without the other: the page is usable with a file and the default method.
    const [methods, samples] = await Promise.allSettled([getJson('v1/methods'), getJson('v1/samples')]);
    if (methods.status === 'fulfilled') fillMethods(methods.value);
    if (samples.status === 'fulfilled') fillSamples(samples.value);
    const failed = [methods, samples].find((r) => r.status === 'rejected');
    if (failed) throw failed.reason;
    showStatus('Ready', 'ok');
  } catch (e) {
    showError(e);
  }
  setBusy(0);
}

init();
