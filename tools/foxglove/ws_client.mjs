// A Foxglove WebSocket client, as the Foxglove app connects to a live bridge:
// @foxglove/ws-protocol's FoxgloveClient over npm `ws` with the SDK's subprotocol
// (foxglove.sdk.v1), every advertised channel subscribed, each message decoded with
// @foxglove/rosmsg (the channel's ros2msg schema) and @foxglove/rosmsg2-serialization.
//
//   node tools/foxglove/ws_client.mjs URL SECONDS [--stall S] [--start TOPIC]
//
// Connects (retrying for up to 30 s while the bridge starts), listens SECONDS from the first
// message of TOPIC (default /rig/signals: the rig's data, not the graph starting up), and
// prints one JSON object: per topic the schema name and encodings, messages
// received, their rate over the listening time, and the first decoded message (numeric
// arrays cut to 8 items, arrays of messages to 64, bigints as strings); `errors` lists what failed to parse or decode. With --stall S
// the client stops reading for S seconds after the first message, then disconnects without
// a goodbye: a viewer that hangs and drops away. Exit status 0 when it heard something and
// decoded all, 1 otherwise.
//
// foxglove-sdk 0.30 sends a channel's advertisement before it registers the channel for the
// client, so a subscription answered at once can be refused ("Unknown channel ID: N", a
// status message). The client then subscribes again, as a user would re-add the topic;
// `resubscribed` counts it and `status` lists every status message the server sent.

import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import pkg from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = pkg;
const [url, secondsArg, ...rest] = process.argv.slice(2);
const seconds = Number(secondsArg);
const option = (name, fallback) => {
  const i = rest.indexOf(name);
  return i >= 0 ? rest[i + 1] : fallback;
};
const stall = Number(option("--stall", 0));
const startTopic = option("--start", "/rig/signals");
const out = { url, topics: {}, errors: [], time_messages: 0, status: [], resubscribed: 0 };

function plain(value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value.slice(0, 8), (v) => plain(v));
  if (Array.isArray(value)) return value.slice(0, 64).map(plain);
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

let finished = false;
function finish(code) {
  if (finished) return; // the exit waits for the pipe: later events must not print again
  finished = true;
  // Exit once the pipe has taken it all: an exit at once cuts a pipe's output at 64 KiB.
  process.stdout.write(JSON.stringify(out) + "\n", () => process.exit(code));
}

const bySubscription = new Map();
const byChannel = new Map();
const deadline = Date.now() + 30_000;
let ws;
let client;
let started;

// The client is built on the socket before it opens: the server advertises its channels
// the moment the connection is up, and a message that arrives before a listener is lost.
function connect() {
  ws = new WebSocket(url, ["foxglove.sdk.v1"]);
  ws.binaryType = "arraybuffer";
  let opened = false;
  ws.once("open", () => {
    opened = true;
  });
  ws.once("error", (err) => {
    if (opened) return;
    if (Date.now() > deadline) {
      out.errors.push(`connect: ${err.message}`);
      finish(1);
    }
    setTimeout(connect, 250); // the bridge is still starting
  });
  client = new FoxgloveClient({ ws });
  listen(client);
}

function listen(client) {
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      const topic = (out.topics[ch.topic] ??= {
        schema_name: ch.schemaName,
        schema_encoding: ch.schemaEncoding,
        encoding: ch.encoding,
        count: 0,
        first: null,
      });
      let reader;
      try {
        reader = new MessageReader(parse(ch.schema, { ros2: true }));
      } catch (err) {
        out.errors.push(`${ch.topic}: schema: ${err.message}`);
        continue;
      }
      byChannel.set(ch.id, { topic, reader, name: ch.topic });
      bySubscription.set(client.subscribe(ch.id), byChannel.get(ch.id));
    }
  });

  client.on("status", (status) => {
    out.status.push(`${status.level} ${status.message}`);
    const refused = /^Unknown channel ID: (\d+)$/.exec(status.message);
    const channel = refused && byChannel.get(Number(refused[1]));
    if (channel) {
      out.resubscribed += 1;
      setTimeout(() => bySubscription.set(client.subscribe(Number(refused[1])), channel), 50);
    }
  });

  client.on("time", () => {
    out.time_messages += 1;
  });

  client.on("message", ({ subscriptionId, data }) => {
    const sub = bySubscription.get(subscriptionId);
    if (!sub) return;
    if (started === undefined && sub.name === startTopic) {
      started = Date.now();
      if (stall > 0) {
        ws.pause(); // stop reading: the server's backlog for this client fills
        setTimeout(() => {
          ws.terminate(); // and drop away without a close handshake
          out.stalled_s = stall;
          finish(0);
        }, stall * 1000);
      } else {
        setTimeout(() => {
          for (const t of Object.values(out.topics)) t.rate_hz = t.count / seconds;
          finish(out.errors.length || Object.keys(out.topics).length === 0 ? 1 : 0);
        }, seconds * 1000);
      }
    }
    try {
      const msg = sub.reader.readMessage(data);
      if (sub.topic.count === 0) sub.topic.first = plain(msg);
      sub.topic.count += 1;
    } catch (err) {
      out.errors.push(`${sub.name}: ${err.message}`);
    }
  });
}

connect();
setTimeout(() => {
  out.errors.push("no message within 60 s");
  finish(1);
}, 60_000 + seconds * 1000);
