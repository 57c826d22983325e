// Check a Foxglove layout against a bag's messages as Foxglove decodes them (bag.mjs): every
// message path of every Plot, Table and State Transitions panel (and the topic of a Diagnostic
// summary) is parsed with Foxglove's grammar and evaluated on every message of its topic
// (message_path.mjs).
//
//   node tools/foxglove/layout_check.mjs LAYOUT BAG
//
// Prints one JSON object: per path its panel, role ("x", "series", "table", "state",
// "topic"), topic, the messages on that topic, how many gave at least one item, the kinds of
// items seen (number, string, object, array, ...), how many items were finite numbers and the
// largest of them (`max`);
// for a Plot against an array (xAxisVal
// "currentCustom") the messages whose series and x array differ in length; `errors` for
// paths that do not parse and a bag that does not decode. Exit status 0 when nothing
// failed to parse or decode, 1 otherwise, 2 on bad usage.

import { readFileSync } from "node:fs";

import { readBag } from "./bag.mjs";
import { evaluate, parseMessagePath } from "./message_path.mjs";

function kind(v) {
  if (ArrayBuffer.isView(v) || Array.isArray(v)) return "array";
  if (v === null) return "null";
  return typeof v;
}

async function main() {
  const [layoutFile, bag] = process.argv.slice(2);
  if (!layoutFile || !bag) {
    process.stderr.write("layout_check.mjs: error: usage: layout_check.mjs LAYOUT BAG\n");
    process.exit(2);
  }
  const layout = JSON.parse(readFileSync(layoutFile, "utf8"));
  const out = { paths: [], errors: [] };
  const checks = [];
  const add = (panel, role, value, xPath) => {
    const entry = {
      panel,
      role,
      path: value,
      topic: null,
      messages: 0,
      matched: 0,
      kinds: [],
      finite: 0,
      max: null,
    };
    out.paths.push(entry);
    try {
      const parsed = parseMessagePath(value);
      entry.topic = parsed.topicName;
      const x = xPath ? parseMessagePath(xPath) : undefined;
      if (x) entry.length_mismatches = 0;
      checks.push({ entry, parsed, x });
    } catch (err) {
      out.errors.push(`${panel}: ${err.message}`);
    }
  };
  for (const [panel, config] of Object.entries(layout.configById)) {
    const type = panel.split("!")[0];
    if (type === "Plot") {
      const xPath = config.xAxisVal === "currentCustom" ? config.xAxisPath?.value : undefined;
      if (xPath) add(panel, "x", xPath);
      for (const p of config.paths) add(panel, "series", p.value, xPath);
    } else if (type === "Table") {
      add(panel, "table", config.topicPath);
    } else if (type === "StateTransitions") {
      for (const p of config.paths) add(panel, "state", p.value);
    } else if (type === "DiagnosticSummary") {
      add(panel, "topic", config.topicToRender);
    }
  }
  for await (const item of readBag(bag, out.errors)) {
    if (item.kind !== "message") continue;
    for (const { entry, parsed, x } of checks) {
      if (parsed.topicName !== item.topic) continue;
      entry.messages += 1;
      const items = evaluate(parsed, item.message);
      if (items.length) entry.matched += 1;
      for (const v of items) {
        if (!entry.kinds.includes(kind(v))) entry.kinds.push(kind(v));
        if (Number.isFinite(v)) {
          entry.finite += 1;
          if (entry.max === null || v > entry.max) entry.max = v;
        }
      }
      if (x && x.topicName === item.topic && evaluate(x, item.message).length !== items.length) {
        entry.length_mismatches += 1;
      }
    }
  }
  // Exit once the pipe has taken it all: an exit at once cuts a pipe's output at 64 KiB.
  const code = out.errors.length ? 1 : 0;
  process.stdout.write(JSON.stringify(out) + "\n", () => process.exit(code));
}

main();
