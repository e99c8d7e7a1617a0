// Short video clips of the walker canvas: the browser's own encoder (MediaRecorder over
// canvas.captureStream), WebM, downloaded as a file. No library and nothing sent anywhere.

/** WebM types to try, best first; the first the browser can encode is used. */
const TYPES = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'];

/** The WebM type this browser records, or null when it cannot record a canvas. */
export function clipType() {
  if (typeof MediaRecorder === 'undefined' || typeof HTMLCanvasElement === 'undefined'
      || typeof HTMLCanvasElement.prototype.captureStream !== 'function') return null;
  return TYPES.find((t) => MediaRecorder.isTypeSupported(t)) ?? null;
}

/**
 * Records a canvas into a WebM clip.
 * start() begins; stop() (or the time limit) ends and resolves with the Blob.
 */
export class ClipRecorder {
  /**
   * @param {HTMLCanvasElement} canvas the canvas to film
   * @param {{fps?: number, maxSeconds?: number}} options frames per second (1–60, default 30)
   *   and the longest clip, s (1–60, default 10)
   */
  constructor(canvas, { fps = 30, maxSeconds = 10 } = {}) {
    if (!(canvas instanceof HTMLCanvasElement)) throw new TypeError('ClipRecorder needs a canvas element');
    for (const [name, v] of [['fps', fps], ['maxSeconds', maxSeconds]]) {
      if (!(Number.isFinite(v) && v >= 1 && v <= 60)) throw new RangeError(`${name} must be in 1..60, got ${v}`);
    }
    this.type = clipType();
    if (this.type === null) throw new Error('this browser cannot record a canvas (no MediaRecorder with WebM)');
    this.canvas = canvas;
    this.fps = fps;
    this.maxSeconds = maxSeconds;
    this.recorder = null;
    this.done = null;
  }

  /** Whether a clip is being recorded. */
  get recording() { return this.recorder !== null && this.recorder.state === 'recording'; }

  /** Starts a clip; a promise of its Blob is returned and kept as `done`. */
  start() {
    if (this.recording) return this.done;
    const stream = this.canvas.captureStream(this.fps);
    const recorder = new MediaRecorder(stream, { mimeType: this.type });
    const chunks = [];
    this.recorder = recorder;
    this.done = new Promise((resolve, reject) => {
      recorder.ondataavailable = (e) => { if (e.data.size > 0) chunks.push(e.data); };
      recorder.onerror = (e) => reject(e.error ?? new Error('recording failed'));
      recorder.onstop = () => {
        clearTimeout(this.timer);
        for (const track of stream.getTracks()) track.stop();
        this.recorder = null;
        resolve(new Blob(chunks, { type: this.type.split(';')[0] }));
      };
    });
    // A chunk a second, so that a clip stopped early still has its data.
    recorder.start(1000);
    this.timer = setTimeout(() => this.stop(), this.maxSeconds * 1000);
    return this.done;
  }

  /** Ends the clip (no-op when none is being recorded); resolves with its Blob. */
  stop() {
    if (this.recording) this.recorder.stop();
    return this.done;
  }
}
