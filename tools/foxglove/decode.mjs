// Decode every message of a bag with Foxglove's own libraries, as the Foxglove app does for
// an MCAP file (bag.mjs). A schema Foxglove cannot parse or a message it cannot decode is an
// error here too.
//
//   node tools/foxglove/decode.mjs BAG [--all TOPIC]
//
// BAG is a rosbag2 directory (every *.mcap in it, in name order) or one .mcap file. Prints
// one JSON object: per topic its type, schema encoding, message count and first message
// (typed arrays as lists, at most 64 items, bigints and non-finite numbers as strings: JSON
// has neither), the schema names, and
// `errors` (empty when everything decoded). With --all TOPIC, every message of that topic
// is listed too. Exit status 0 when every message decoded, 1 otherwise, 2 on bad usage.

import { readBag } from "./bag.mjs";

const ITEMS = 64;

function usage(message) {
  process.stderr.write(`decode.mjs: error: ${message}\n`);
  process.exit(2);
}

function plain(value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value.slice(0, ITEMS), plain);
  if (Array.isArray(value)) return value.slice(0, ITEMS).map(plain);
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  if (typeof value === "number" && !Number.isFinite(value)) return String(value);
  return value;
}

async function main() {
  const args = process.argv.slice(2);
  if (args.length < 1) usage("usage: decode.mjs BAG [--all TOPIC]");
  const all = args[1] === "--all" ? args[2] : undefined;
  const out = { files: [], topics: {}, schemas: [], errors: [] };
  for await (const item of readBag(args[0], out.errors)) {
    if (item.kind === "file") {
      out.files.push(item.file);
    } else if (item.kind === "channel") {
      const { schema } = item;
      if (schema && !out.schemas.includes(schema.name)) out.schemas.push(schema.name);
      out.topics[item.topic] ??= {
        type: schema?.name,
        schema_encoding: schema?.encoding,
        message_encoding: item.messageEncoding,
        count: 0,
        first: null,
      };
    } else {
      const topic = out.topics[item.topic];
      if (topic.count === 0) topic.first = plain(item.message);
      if (item.topic === all) (topic.all ??= []).push(plain(item.message));
      topic.count += 1;
    }
  }
  // Exit once the pipe has taken it all: an exit at once cuts a pipe's output at 64 KiB.
  const code = out.errors.length ? 1 : 0;
  process.stdout.write(JSON.stringify(out) + "\n", () => process.exit(code));
}

main();
