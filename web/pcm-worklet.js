// AudioWorkletProcessor: the microphone, mixed to mono, resampled to 16 kHz and posted to the
// main thread as Int16 (s16le on every platform the page runs on) chunks of ~20 ms.
//
// Resampling is a band-limited interpolation (a Blackman-windowed sinc evaluated at each output
// sample's exact position in the input), so any input rate works (44.1k, 48k, 96k, even 8k)
// and there is no aliasing from the speech above 8 kHz a 48 kHz microphone delivers. The
// kernel is tabulated finely once and linearly interpolated, which costs a few multiplies per
// tap instead of a sin() per tap. The input history is kept between the 128-sample blocks, so
// the output is the same however the audio is cut.
//
// Messages in: 'flush' (post what is held, then the string 'flushed'), 'stop' (end processing).
// Messages out: ArrayBuffer (Int16 samples), then 'flushed' once after a 'flush'.

const ZERO_CROSSINGS = 16;     // per side: 1.1 ms of look-ahead at 48 kHz, -45 dB by 8.2 kHz
const TABLE_STEPS = 512;       // kernel samples per input sample
const PASS_FRACTION = 0.9;     // cutoff as a share of the lower rate's Nyquist frequency

class SincResampler {
  constructor(inRate, outRate) {
    this.step = inRate / outRate;                       // input samples per output sample
    const cutoff = PASS_FRACTION * 0.5 * Math.min(inRate, outRate) / inRate;  // cycles/input sample
    this.halfWidth = ZERO_CROSSINGS / (2 * cutoff);     // input samples each side
    this.table = SincResampler.kernel(cutoff, this.halfWidth);
    // Zeros before the first sample, so the first output is centred on input time 0.
    const pad = Math.ceil(this.halfWidth);
    this.history = new Float32Array(pad + 4096);
    this.length = pad;
    this.position = pad;                                // next output's input position
  }

  // h(t) = 2fc sinc(2fc t) w(t), tabulated for t = 0 .. halfWidth (it is even).
  static kernel(cutoff, halfWidth) {
    const n = Math.ceil(halfWidth * TABLE_STEPS) + 2;
    const table = new Float32Array(n);
    for (let i = 0; i < n; i++) {
      const t = i / TABLE_STEPS;
      if (t >= halfWidth) break;                        // zero beyond the window
      const x = 2 * cutoff * t;
      const sinc = x === 0 ? 1 : Math.sin(Math.PI * x) / (Math.PI * x);
      const u = 0.5 + 0.5 * t / halfWidth;              // Blackman over [-hw, hw] -> u in [0, 1]
      const w = 0.42 - 0.5 * Math.cos(2 * Math.PI * u) + 0.08 * Math.cos(4 * Math.PI * u);
      table[i] = 2 * cutoff * sinc * w;
    }
    return table;
  }

  weight(t) {
    const x = Math.abs(t) * TABLE_STEPS;
    const i = Math.floor(x);
    if (i + 1 >= this.table.length) return 0;
    const f = x - i;
    return this.table[i] + f * (this.table[i + 1] - this.table[i]);
  }

  append(samples) {
    if (this.length + samples.length > this.history.length) {
      const grown = new Float32Array(2 * (this.length + samples.length));
      grown.set(this.history.subarray(0, this.length));
      this.history = grown;
    }
    this.history.set(samples, this.length);
    this.length += samples.length;
  }

  // Calls emit(sample) for every output sample whose kernel the held input covers.
  process(samples, emit) {
    this.append(samples);
    const x = this.history, hw = this.halfWidth;
    while (this.position + hw < this.length) {
      const p = this.position;
      let sum = 0;
      for (let k = Math.ceil(p - hw); k <= Math.floor(p + hw); k++) sum += x[k] * this.weight(p - k);
      emit(sum);
      this.position += this.step;
    }
    this.discardConsumed();
  }

  // Drops the input no later output can reach; shifting by whole samples keeps the position
  // small, so it never loses precision however long the stream runs.
  discardConsumed() {
    const keepFrom = Math.floor(this.position - this.halfWidth) - 1;
    if (keepFrom <= 0) return;
    this.history.copyWithin(0, keepFrom, this.length);
    this.length -= keepFrom;
    this.position -= keepFrom;
  }
}

class PcmProcessor extends AudioWorkletProcessor {
  constructor(options) {
    super();
    const opts = (options && options.processorOptions) || {};
    const outRate = opts.targetRate || 16000;
    this.resampler = new SincResampler(sampleRate, outRate);   // sampleRate: the context's
    this.chunk = new Int16Array(Math.round(outRate * (opts.chunkMs || 20) / 1000));
    this.filled = 0;
    this.mono = new Float32Array(128);
    this.running = true;
    this.port.onmessage = (e) => this.onMessage(e.data);
  }

  onMessage(message) {
    if (message === 'flush') {
      this.post(this.filled);
      this.port.postMessage('flushed');
    } else if (message === 'stop') {
      this.running = false;
    }
  }

  post(count) {
    if (count === 0) return;
    const out = this.chunk.slice(0, count);
    this.port.postMessage(out.buffer, [out.buffer]);
    this.filled = 0;
  }

  push(sample) {
    const v = Math.max(-1, Math.min(1, sample));
    this.chunk[this.filled++] = Math.round(v < 0 ? v * 32768 : v * 32767);
    if (this.filled === this.chunk.length) this.post(this.filled);
  }

  // Average of the channels: a stereo microphone must not cancel or double.
  mixDown(channels) {
    const n = channels[0].length;
    if (this.mono.length !== n) this.mono = new Float32Array(n);
    this.mono.fill(0);
    for (const c of channels) for (let i = 0; i < n; i++) this.mono[i] += c[i];
    if (channels.length > 1) for (let i = 0; i < n; i++) this.mono[i] /= channels.length;
    return this.mono;
  }

  process(inputs) {
    const channels = inputs[0];
    if (channels && channels.length > 0) {
      this.resampler.process(this.mixDown(channels), (s) => this.push(s));
    }
    return this.running;  // outputs stay silent: the node is connected only to be pulled
  }
}

registerProcessor('pcm-16k', PcmProcessor);
