// Adds the capture worklet (web/capture_worklet.js, processor 'avhmm-capture') to an
// AudioContext once: the demo's audio graph (app/audio.js) and createLipSync (lipsync.js)
// share it, and a processor name registered twice on one context is an error. Resolved
// against this file, so it works where the demo serves web/ and inside the npm package.
const added = new WeakMap();  // context → Promise of addModule

export function addCaptureWorklet(context) {
  let promise = added.get(context);
  if (!promise) {
    promise = context.audioWorklet.addModule(new URL('../capture_worklet.js', import.meta.url).href);
    added.set(context, promise);
    promise.catch(() => added.delete(context));  // a later call may try again
  }
  return promise;
}
