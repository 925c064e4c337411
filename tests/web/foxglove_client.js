// A real Foxglove client (@foxglove/ws-protocol's FoxgloveClient over the `ws` package) against
// wingman-monitor --http: subscribes to every advertised channel and waits until each UAV's channel
// has streamed the run's last step. Prints, on stdout, one JSON object:
//   {serverInfo, channels: [{id, topic, encoding, schemaName, schemaEncoding, schema}],
//    last: {topic: message}, timestamps: {topic: "ns"}, messages: count}
// Usage: node foxglove_client.js ws://HOST:PORT TIMEOUT_SECONDS
// Exit 0 when done; 1 on a timeout or an error (named on stderr).
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, timeoutText] = process.argv.slice(2);
if (!url) {
  console.error("usage: node foxglove_client.js ws://HOST:PORT [TIMEOUT_SECONDS]");
  process.exit(2);
}
const timeoutMs = 1000 * Number(timeoutText || 60);

const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const decoder = new TextDecoder();
let serverInfo = null;
const channels = new Map();  // id -> channel
const topicOfSub = new Map();
const last = {}, timestamps = {};
let messages = 0, steps = null;

function fail(why) {
  console.error("foxglove_client: " + why);
  process.exit(1);
}
const timer = setTimeout(() => {
  const pending = [...channels.values()].map((c) => c.topic)
    .filter((t) => t !== "formation" && !(last[t] && last[t].step === steps));
  fail(`timed out after ${timeoutMs / 1000} s; steps ${steps}; not at the last step: ${pending.join(", ")}`);
}, timeoutMs);

function done() {
  if (steps === null || channels.size === 0) return false;
  for (const c of channels.values())
    if (c.topic !== "formation" && !(last[c.topic] && last[c.topic].step === steps)) return false;
  return true;
}

client.on("error", (e) => fail("error: " + (e && e.message ? e.message : e)));
client.on("close", () => { if (!done()) fail("connection closed before the last step"); });
client.on("serverInfo", (info) => { serverInfo = info; });
client.on("status", (s) => console.error(`status (level ${s.level}): ${s.message}`));
client.on("advertise", (list) => {
  for (const c of list) {
    channels.set(c.id, c);
    topicOfSub.set(client.subscribe(c.id), c.topic);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topicOfSub.get(subscriptionId);
  if (topic === undefined) fail("message for unknown subscription " + subscriptionId);
  const msg = JSON.parse(decoder.decode(data));
  messages += 1;
  last[topic] = msg;
  timestamps[topic] = timestamp.toString();
  if (topic === "formation") steps = msg.steps;
  if (done()) {
    clearTimeout(timer);
    process.stdout.write(JSON.stringify({
      serverInfo, channels: [...channels.values()], last, timestamps, messages,
    }) + "\n", () => process.exit(0));
  }
});
