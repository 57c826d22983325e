// Read a bag as the Foxglove app reads an MCAP file: @mcap/core reads the records (zstd and
// lz4 chunks through Foxglove's wasm decompressors, CRCs checked), @foxglove/rosmsg parses
// each ros2msg schema, and @foxglove/rosmsg2-serialization decodes each CDR message. Shared by
// decode.mjs and layout_check.mjs.

import { readdirSync, readFileSync, statSync } from "node:fs";
import { join } from "node:path";

import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import lz4 from "@foxglove/wasm-lz4";
import zstd from "@foxglove/wasm-zstd";
import { McapStreamReader } from "@mcap/core";

// A rosbag2 directory (every *.mcap in it, in name order) or one .mcap file.
export function bagFiles(path) {
  if (statSync(path).isDirectory()) {
    return readdirSync(path)
      .filter((f) => f.endsWith(".mcap"))
      .sort()
      .map((f) => join(path, f));
  }
  return [path];
}

// Every record of the bag as Foxglove sees it, in file order: {kind: "channel", topic,
// schema, messageEncoding} once per channel, then {kind: "message", topic, logTime, message}.
// What cannot be parsed or decoded is pushed onto `errors` as one line and skipped.
export async function* readBag(path, errors) {
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
    lz4: (buffer, size) => lz4.decompress(buffer, Number(size)),
  };
  for (const file of bagFiles(path)) {
    yield { kind: "file", file };
    const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
    const schemas = new Map();
    const channels = new Map();
    const counts = new Map();
    try {
      reader.append(readFileSync(file));
      for (let record; (record = reader.nextRecord()); ) {
        if (record.type === "Schema") {
          schemas.set(record.id, record);
        } else if (record.type === "Channel") {
          if (channels.has(record.id)) continue; // repeated in the summary
          const schema = schemas.get(record.schemaId);
          let messageReader;
          try {
            const text = new TextDecoder().decode(schema.data);
            messageReader = new MessageReader(parse(text, { ros2: true }));
          } catch (err) {
            errors.push(`${record.topic}: schema ${schema?.name}: ${err.message}`);
          }
          channels.set(record.id, { record, messageReader });
          yield { kind: "channel", topic: record.topic, schema, messageEncoding: record.messageEncoding };
        } else if (record.type === "Message") {
          const channel = channels.get(record.channelId);
          if (!channel.messageReader) continue;
          const topic = channel.record.topic;
          const n = counts.get(topic) ?? 0;
          counts.set(topic, n + 1);
          let message;
          try {
            message = channel.messageReader.readMessage(record.data);
          } catch (err) {
            errors.push(`${topic} #${n}: ${err.message}`);
            continue;
          }
          yield { kind: "message", topic, logTime: record.logTime, message };
        }
      }
      if (!reader.done()) errors.push(`${file}: ends before its footer`);
    } catch (err) {
      errors.push(`${file}: ${err.message}`);
    }
  }
}
