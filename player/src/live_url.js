// A live source's URL: mqtt:// / mqtts:// (the broker's WebSocket listener) or ws:// / wss://.
export function isLiveUrl(name) { return /^(mqtt|mqtts|ws|wss):\/\//i.test(String(name)); }
