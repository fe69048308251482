// The demo's "Lip-sync a stream" mode: createLipSync (../lipsync.js) on an <audio> element
// playing a URL, or on the remote track of a WebRTC loopback (two RTCPeerConnections in the
// page: the microphone sent, the received track lip-synced and played). The sound is played
// through sync.output, delayed by sync.latencySeconds, so the face (sync.frameNow()) keeps step.
import { createLipSync } from '../lipsync.js';
import { openMicrophone } from './audio.js';

/** Two RTCPeerConnections in the page: `stream` sent by one, resolves to {remote: the other's MediaStream, close()}. */
export async function webrtcLoopback(stream) {
  const sender = new RTCPeerConnection(), receiver = new RTCPeerConnection();
  sender.onicecandidate = (e) => { if (e.candidate) receiver.addIceCandidate(e.candidate).catch(() => {}); };
  receiver.onicecandidate = (e) => { if (e.candidate) sender.addIceCandidate(e.candidate).catch(() => {}); };
  const received = new Promise((resolve) => { receiver.ontrack = (e) => resolve(e.track); });
  for (const track of stream.getAudioTracks()) sender.addTrack(track, stream);
  await sender.setLocalDescription(await sender.createOffer());
  await receiver.setRemoteDescription(sender.localDescription);
  await receiver.setLocalDescription(await receiver.createAnswer());
  await sender.setRemoteDescription(receiver.localDescription);
  const track = await received;
  return { remote: new MediaStream([track]), close: () => { sender.close(); receiver.close(); } };
}

/**
 * Starts the mode: `kind` 'url' (with `url`) or 'call'. `onEvent(event)` gets the lip sync's
 * events. Resolves to {sync, what (for the page), stop()}; rejects with a readable Error.
 */
export async function startStream({ context, kind, url, model, onEvent }) {
  let sync, cleanup = () => {}, what;
  if (kind === 'url') {
    if (!url) throw new Error('Give the URL of an audio file or stream to lip-sync.');
    const audio = new Audio();
    audio.crossOrigin = 'anonymous';  // another site's audio must allow CORS, or Web Audio hears silence
    audio.src = url;
    sync = await createLipSync(context, { source: audio, model });
    await audio.play().catch((error) => { sync.dispose(); throw new Error(`${url}: the browser cannot play it (${error.message})`); });
    cleanup = () => { audio.pause(); audio.removeAttribute('src'); audio.load(); };
    what = `stream ${url.split('/').pop()}`;
  } else if (kind === 'call') {
    const mic = await openMicrophone();
    const call = await webrtcLoopback(mic);
    sync = await createLipSync(context, { source: call.remote, model });
    cleanup = () => { call.close(); mic.getTracks().forEach((t) => t.stop()); };
    what = 'WebRTC loopback (the microphone sent and received)';
  } else {
    throw new Error(`unknown stream kind ${kind}`);
  }
  for (const type of ['error', 'ended', 'stalled', 'resumed', 'underrun', 'notice']) sync.addEventListener(type, onEvent);
  sync.output.connect(context.destination);
  return { sync, what, stop: () => { sync.dispose(); cleanup(); } };
}
