// Shared by ws-check.mjs and mcap-check.mjs: a decoder per (schema name, omgidl schema text),
// built with Foxglove's own parser and CDR reader, and JSON output of decoded messages.
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const readers = new Map();

// Throws if the schema does not parse or does not define the named type.
export function readerFor(schemaName, schemaText) {
  const key = schemaName + "\u0000" + schemaText;
  let r = readers.get(key);
  if (!r) {
    const definitions = parseIDL(schemaText);
    if (!definitions.some((d) => d.name === schemaName)) {
      throw new Error(`schema does not define ${schemaName}`);
    }
    r = new MessageReader(schemaName, definitions);
    readers.set(key, r);
  }
  return r;
}

// JSON with bigint (64-bit integers) as numbers and typed arrays as arrays.
export function toJson(value) {
  return JSON.stringify(value, (_k, v) => {
    if (typeof v === "bigint") return Number(v);
    if (ArrayBuffer.isView(v)) return Array.from(v);
    return v;
  });
}
