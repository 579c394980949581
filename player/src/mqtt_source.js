// A live BBA stream from an MQTT broker over WebSocket (npm mqtt, its browser build; SPEC.md
// §11): subscribes to TOPIC and TOPIC/join, hands every message to a LiveReceiver
// (live_receiver.js) and leaves TOPIC/join once joined. The status (onStatus) has the join
// point (joinSeq, joinFrame) and the receiver's counts: joinGapUnits / joinGapFrames (the join
// gap of SPEC.md §11.3 item 4) apart from unitsLost (losses after it).
//   stream=mqtt://HOST:PORT/TOPIC   the broker's WebSocket listener at HOST:PORT (a browser
//                                   cannot open MQTT's own TCP port)
//   stream=ws://HOST:PORT[/PATH]&topic=TOPIC (or wss://)
import mqtt from 'mqtt';
import { joinTopic } from './live_message.js';
import { LiveReceiver } from './live_receiver.js';

export { isLiveUrl } from './live_url.js';

// -> { url (ws:// or wss://), topic }
export function liveEndpoint(name, topic) {
  const u = new URL(String(name));
  const scheme = u.protocol.toLowerCase();
  if (scheme === 'mqtt:' || scheme === 'mqtts:') {
    const t = topic || decodeURIComponent(u.pathname.replace(/^\//, ''));
    if (!t) throw new Error(`${name}: no topic (mqtt://HOST:PORT/TOPIC)`);
    return { url: `${scheme === 'mqtts:' ? 'wss' : 'ws'}://${u.host}/`, topic: t };
  }
  if (!topic) throw new Error(`${name}: a WebSocket broker URL needs &topic=TOPIC`);
  return { url: u.href, topic };
}

// Connects and subscribes; resolves when subscribed. callbacks: onStatus(object),
// onReceiver(LiveReceiver) (at once: its counts for the caller's progress messages).
export function openLive(name, topic, stream, { onFrames, onHeader, onEnd, onStatus, onReceiver }) {
  const ep = liveEndpoint(name, topic);
  const jt = joinTopic(ep.topic);
  const status = { url: ep.url, topic: ep.topic, subscribed: false, joined: false, joinSeq: null, joinFrame: null, messages: 0, malformed: 0,
                   joinGapUnits: 0, joinGapFrames: 0, unitsLost: 0, ended: false };
  const counts = () => Object.assign(status, { malformed: receiver.malformed, joinGapUnits: receiver.joinGapUnits,
                                               joinGapFrames: receiver.joinGapFrames, unitsLost: receiver.unitsLost });
  let receiver = null;
  const client = mqtt.connect(ep.url, { protocolVersion: 4, reconnectPeriod: 0, connectTimeout: 10000, clean: true });
  receiver = new LiveReceiver(stream, {
    onFrames,
    onHeader,
    onEnd: (info) => {
      counts();
      Object.assign(status, { ended: true, ...info });
      onStatus(status);
      onEnd(info);
      client.end(true);
    },
  });
  if (onReceiver) onReceiver(receiver);
  return new Promise((resolve, reject) => {
    client.on('error', (e) => reject(new Error(`${ep.url}: ${e.message || e}`)));
    client.on('connect', () => {
      client.subscribe([ep.topic, jt], { qos: 0 }, (err) => {
        if (err) { reject(new Error(`${ep.url}: subscribe ${ep.topic}: ${err.message || err}`)); return; }
        status.subscribed = true;
        onStatus(status);
        resolve(status);
      });
    });
    client.on('message', (t, payload) => {
      status.messages++;
      const wasJoined = receiver.joined;
      try {
        receiver.message(new Uint8Array(payload.buffer, payload.byteOffset, payload.byteLength), t === jt);
      } catch (e) {
        reject(e);
        onStatus({ ...status, error: String(e.message || e) });
        return;
      }
      counts();
      if (!wasJoined && receiver.joined) {
        Object.assign(status, { joined: true, joinSeq: receiver.joinSeq, joinFrame: receiver.joinFrame });
        client.unsubscribe(jt);
        onStatus(status);
      }
    });
  });
}
