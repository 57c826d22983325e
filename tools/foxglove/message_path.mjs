// Foxglove's message paths, parsed and evaluated as its panels do, for checking a layout
// against real messages. The grammar is Foxglove's (packages/message-path/src/grammar.ne in
// the open-source Foxglove Studio, carried on in Lichtblick):
//
//   /topic/name  then elements  .field  .field[3]  .field[1:4]  .field[:]  {a.b==value}
//   then an optional modifier  .@name
//
// A filter's value is an integer, a 'string' or "string", true, false or a $variable; a
// filter right after the topic tests the message itself, after a slice each element. The
// evaluation follows simpleGetMessagePathDataItems: a name maps each value to its field
// (a missing field ends that value), a slice spreads an array's items in [start, end], a
// filter keeps the values whose field equals the filter's value.

const ID = /[a-zA-Z0-9_-]/;

export function parseMessagePath(text) {
  let i = 0;
  const fail = (what) => {
    throw new Error(`${JSON.stringify(text)}: ${what} at ${i}`);
  };
  const id = () => {
    const start = i;
    while (i < text.length && ID.test(text[i])) i += 1;
    return text.slice(start, i);
  };
  let topicName = "";
  while (text[i] === "/") {
    i += 1;
    topicName += "/" + id();
  }
  if (!topicName) fail("no topic name");
  const parts = [];
  let modifier;
  const value = () => {
    if (text[i] === "'" || text[i] === '"') {
      const quote = text[i];
      const end = text.indexOf(quote, i + 1);
      if (end < 0) fail("unterminated string");
      const v = text.slice(i + 1, end);
      i = end + 1;
      return v;
    }
    if (text.startsWith("true", i)) return (i += 4), true;
    if (text.startsWith("false", i)) return (i += 5), false;
    if (text[i] === "$") return (i += 1), { variable: id() };
    const m = /^-?[0-9]+/.exec(text.slice(i));
    if (!m) fail("filter value (integer, string, boolean or $variable)");
    i += m[0].length;
    return BigInt(m[0]);
  };
  const filter = () => {
    i += 1; // {
    const path = [id()];
    while (text[i] === ".") {
      i += 1;
      path.push(id());
    }
    if (!text.startsWith("==", i)) fail("'==' in filter");
    i += 2;
    const v = value();
    if (text[i] !== "}") fail("'}' closing the filter");
    i += 1;
    parts.push({ type: "filter", path, value: v });
  };
  const sliceValue = () => {
    const m = /^-?[0-9]+/.exec(text.slice(i));
    if (!m) return undefined;
    i += m[0].length;
    return Number(m[0]);
  };
  while (i < text.length) {
    if (text[i] === "{") {
      filter();
    } else if (text.startsWith(".@", i)) {
      i += 2;
      modifier = id();
      if (i !== text.length) fail("text after the modifier");
    } else if (text[i] === ".") {
      i += 1;
      const name = id();
      if (!name) fail("field name");
      parts.push({ type: "name", name });
      if (text[i] === "[") {
        i += 1;
        const start = sliceValue();
        if (text[i] === "]") {
          if (start === undefined) fail("index");
          parts.push({ type: "slice", start, end: start });
        } else if (text[i] === ":") {
          i += 1;
          const end = sliceValue();
          parts.push({ type: "slice", start: start ?? 0, end: end ?? Infinity });
        } else fail("']' or ':'");
        if (text[i] !== "]") fail("']'");
        i += 1;
      }
      if (text[i] === "{") filter();
    } else fail("'.', '{' or end");
  }
  return { topicName, parts, modifier };
}

function field(value, path) {
  let v = value;
  for (const name of path) {
    if (v == null || typeof v !== "object") return undefined;
    v = v[name];
  }
  return v;
}

function equal(a, b) {
  if (typeof b === "bigint") {
    if (typeof a === "bigint") return a === b;
    if (typeof a === "number") return Number.isInteger(a) && BigInt(a) === b;
    return false;
  }
  return a === b;
}

// The items a parsed path gives for one decoded message; throws on a $variable (the
// layouts checked here use none).
export function evaluate(parsed, message) {
  let values = [message];
  for (const part of parsed.parts) {
    if (part.type === "name") {
      values = values.map((v) => (v == null ? undefined : v[part.name])).filter((v) => v !== undefined);
    } else if (part.type === "slice") {
      const out = [];
      for (const v of values) {
        if (!Array.isArray(v) && !ArrayBuffer.isView(v)) continue;
        const end = Math.min(part.end, v.length - 1);
        for (let k = part.start; k <= end; k += 1) out.push(v[k]);
      }
      values = out;
    } else {
      if (typeof part.value === "object") throw new Error("$variables are not evaluated here");
      values = values.filter((v) => equal(field(v, part.path), part.value));
    }
  }
  return values;
}
