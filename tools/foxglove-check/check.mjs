#!/usr/bin/env node
// Read cagesim MCAP logs with the TypeScript stack Foxglove itself uses and check that
// Foxglove can draw them completely.
//
//   node check.mjs FILE.mcap [FILE.mcap ...]      (prints one JSON summary per file)
//   node check.mjs --schemas SCHEMAS.json          (compiles {name: JSON Schema, ...} only; prints
//                                                   [{name, error}], error null when it compiles)
//
// Ajv runs in strict mode (strict: true: strictSchema, strictTypes, strictTuples,
// strictRequired, strictNumbers): a schema a strict reader would refuse (a union
// "type": ["number", "string"], a keyword without its type, an unknown keyword) is an error.
//
// For every file:
//  1. McapIndexedReader (@mcap/core, file access through @mcap/nodejs, zstd/lz4 through
//     @mcap/support) opens it and reads every message through the index;
//  2. every protobuf message is decoded with protobufjs from the FileDescriptorSet embedded
//     in its channel's schema, converted the way Foxglove does (Timestamp/Duration ->
//     {sec, nsec}) and validated with ajv (strict) against the official JSON Schema of its type
//     (@foxglove/schemas), so field names and types are Foxglove's;
//  3. every JSON message is parsed and validated with ajv against its channel's JSON Schema
//     (compiled in strict mode),
//     and a schema that is only {"type": "object"} (nothing for Foxglove's message-path and
//     plot pickers) is an error;
//  4. the file is read again from the start with McapStreamReader with CRC validation
//     (chunk and data CRCs) and must yield the same number of messages;
//  5. every SceneEntity's frame must be reachable from `world` through FrameTransforms
//     logged at or before the entity's time;
//  6. an entity that is sent once (e.g. the capture region) must survive a seek: Foxglove
//     delivers only the last message per topic before the playhead, so at every trial start
//     the last message of that entity's topic must still contain it.
// Exit status: 0 when every file passes, 1 when any check failed, 2 on bad usage.

import { open } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers, protobufFromBinaryDescriptor } from "@mcap/support";
import { createRequire } from "node:module";
import Ajv from "ajv";

const require = createRequire(import.meta.url);
const foxgloveJsonSchemas = require("@foxglove/schemas/jsonschema"); // CommonJS only

const MAX_ERRORS = 50;

function timeOf(ns) {
  return Number(ns) / 1e9;
}

// Foxglove turns google.protobuf.Timestamp / Duration into {sec, nsec}; do the same, and
// render bytes as base64 (what the JSON Schemas of bytes fields expect).
function foxgloveShape(value) {
  if (value instanceof Uint8Array) return Buffer.from(value).toString("base64");
  if (Array.isArray(value)) return value.map(foxgloveShape);
  if (value && typeof value === "object") {
    const keys = Object.keys(value);
    if (keys.length === 2 && "seconds" in value && "nanos" in value) {
      return { sec: Number(value.seconds), nsec: Number(value.nanos) };
    }
    const out = {};
    for (const k of keys) out[k] = foxgloveShape(value[k]);
    return out;
  }
  return value;
}

function strictAjv() {
  return new Ajv({ strict: true, allErrors: false, validateFormats: false });
}

async function checkSchemas(path) {
  const specs = JSON.parse(await (await import("node:fs/promises")).readFile(path, "utf8"));
  const out = [];
  for (const [name, spec] of Object.entries(specs)) {
    try {
      strictAjv().compile(spec);
      out.push({ name, error: null });
    } catch (err) {
      out.push({ name, error: err.message });
    }
  }
  process.stdout.write(JSON.stringify(out, null, 1) + "\n");
  process.exit(out.some((r) => r.error !== null) ? 1 : 0);
}

function isTrivialSchema(schema) {
  const keys = Object.keys(schema).filter((k) => !["title", "description", "$schema", "$id", "$comment"].includes(k));
  return keys.length === 1 && schema.type === "object";
}

async function checkFile(path, decompressHandlers) {
  const errors = [];
  const fail = (msg) => {
    if (errors.length < MAX_ERRORS) errors.push(msg);
  };
  const ajv = strictAjv();
  const summary = { file: path, messages: 0, protobuf: 0, json: 0, entities: 0, topics: {}, transforms: 0, errors };

  // ---- 1. indexed read
  const handle = await open(path, "r");
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
  } catch (err) {
    await handle.close();
    fail(`McapIndexedReader cannot open the file: ${err.message}`);
    return summary;
  }
  const decoders = new Map(); // channel id -> {topic, decode}
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    if (!schema) {
      fail(`channel ${channel.topic}: schema ${channel.schemaId} missing`);
      continue;
    }
    if (channel.messageEncoding === "protobuf") {
      if (schema.encoding !== "protobuf") fail(`channel ${channel.topic}: protobuf messages with a ${schema.encoding} schema`);
      let type;
      try {
        const root = protobufFromBinaryDescriptor(schema.data);
        type = root.lookupType(schema.name);
      } catch (err) {
        fail(`channel ${channel.topic}: cannot build ${schema.name} from the embedded descriptor: ${err.message}`);
        continue;
      }
      const official = foxgloveJsonSchemas[schema.name.replace(/^foxglove\./, "")];
      if (!schema.name.startsWith("foxglove.") || !official) {
        fail(`channel ${channel.topic}: ${schema.name} is not an official Foxglove schema`);
        continue;
      }
      const validate = ajv.compile(official);
      decoders.set(id, {
        topic: channel.topic,
        kind: "protobuf",
        schemaName: schema.name,
        decode(data) {
          const msg = type.decode(data);
          const obj = foxgloveShape(type.toObject(msg, { longs: Number, enums: Number, defaults: true }));
          if (!validate(obj)) throw new Error(`not a valid ${schema.name}: ${ajv.errorsText(validate.errors)}`);
          return obj;
        },
      });
    } else if (channel.messageEncoding === "json") {
      if (schema.encoding !== "jsonschema") {
        fail(`channel ${channel.topic}: JSON messages with a ${schema.encoding || "missing"} schema`);
        continue;
      }
      let spec;
      try {
        spec = JSON.parse(new TextDecoder().decode(schema.data));
      } catch (err) {
        fail(`channel ${channel.topic}: schema is not JSON: ${err.message}`);
        continue;
      }
      if (isTrivialSchema(spec)) fail(`channel ${channel.topic}: JSON Schema ${JSON.stringify(spec)} describes no fields`);
      let validate;
      try {
        validate = ajv.compile(spec);
      } catch (err) {
        fail(`channel ${channel.topic}: invalid JSON Schema: ${err.message}`);
        continue;
      }
      decoders.set(id, {
        topic: channel.topic,
        kind: "json",
        decode(data) {
          const obj = JSON.parse(new TextDecoder().decode(data));
          if (!validate(obj)) throw new Error(`does not match its schema: ${ajv.errorsText(validate.errors)}`);
          return obj;
        },
      });
    } else {
      fail(`channel ${channel.topic}: unexpected message encoding ${channel.messageEncoding}`);
    }
  }

  const transforms = []; // {parent, child, ns}
  const entities = []; // {topic, id, frame, ns}
  const entitySets = new Map(); // topic -> [{ns, ids:Set}]
  const trialStarts = [];
  try {
    for await (const message of reader.readMessages()) {
      summary.messages += 1;
      const dec = decoders.get(message.channelId);
      if (!dec) continue;
      summary.topics[dec.topic] = (summary.topics[dec.topic] || 0) + 1;
      let obj;
      try {
        obj = dec.decode(message.data);
      } catch (err) {
        fail(`${dec.topic} at t=${timeOf(message.logTime)}: ${err.message}`);
        continue;
      }
      summary[dec.kind] += 1;
      if (dec.schemaName === "foxglove.FrameTransform") {
        transforms.push({ parent: obj.parent_frame_id, child: obj.child_frame_id, ns: message.logTime });
      } else if (dec.schemaName === "foxglove.SceneUpdate") {
        const ids = new Set();
        for (const e of obj.entities) {
          summary.entities += 1;
          ids.add(e.id);
          entities.push({ topic: dec.topic, id: e.id, frame: e.frame_id, ns: message.logTime });
        }
        if (!entitySets.has(dec.topic)) entitySets.set(dec.topic, []);
        entitySets.get(dec.topic).push({ ns: message.logTime, ids });
      } else if (dec.kind === "json" && obj && obj.event === "start" && typeof obj.trial === "number") {
        trialStarts.push(message.logTime);
      }
    }
  } catch (err) {
    fail(`reading messages through the index failed: ${err.message}`);
  }
  await handle.close();
  summary.transforms = transforms.length;

  // ---- 4. stream read with CRC validation
  try {
    const bytes = await (await import("node:fs/promises")).readFile(path);
    const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: false });
    stream.append(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
    let streamed = 0;
    let footer = false;
    for (let rec; (rec = stream.nextRecord()); ) {
      if (rec.type === "Message") streamed += 1;
      if (rec.type === "Footer") footer = true;
    }
    if (!stream.done()) fail("McapStreamReader: the file does not end after its footer");
    if (!footer) fail("McapStreamReader: no footer");
    if (streamed !== summary.messages) fail(`McapStreamReader read ${streamed} messages, the index ${summary.messages}`);
    summary.streamed = streamed;
  } catch (err) {
    fail(`McapStreamReader (CRC validation) failed: ${err.message}`);
  }

  // ---- 5. every entity's frame reachable from world at its time
  transforms.sort((a, b) => (a.ns < b.ns ? -1 : a.ns > b.ns ? 1 : 0));
  const reachable = (frame, ns) => {
    if (frame === "world") return true;
    const known = new Map(); // child -> parent, transforms at or before ns
    for (const t of transforms) {
      if (t.ns > ns) break;
      known.set(t.child, t.parent);
    }
    const seen = new Set();
    for (let f = frame; f !== undefined && !seen.has(f); f = known.get(f)) {
      if (f === "world") return true;
      seen.add(f);
    }
    return false;
  };
  let missing = 0;
  for (const e of entities) {
    if (!reachable(e.frame, e.ns)) {
      missing += 1;
      if (missing <= 5) fail(`entity ${e.id} (${e.topic}) at t=${timeOf(e.ns)}: frame ${e.frame} not reachable from world (missing transform)`);
    }
  }
  if (missing > 5) fail(`... ${missing} entities in all have a frame not reachable from world`);

  // ---- 6. entities sent once survive a seek to any trial start
  for (const [topic, sets] of entitySets) {
    const ids = new Set();
    for (const s of sets) for (const id of s.ids) ids.add(id);
    for (const id of ids) {
      const first = sets.find((s) => s.ids.has(id));
      for (const ns of trialStarts) {
        if (ns < first.ns) continue;
        let last = null;
        for (const s of sets) if (s.ns <= ns) last = s;
        if (last && !last.ids.has(id)) {
          fail(`entity ${id} on ${topic} is gone after a seek to t=${timeOf(ns)} (the last ${topic} message before it does not carry it)`);
          break;
        }
      }
    }
  }
  summary.trials = trialStarts.length;
  return summary;
}

async function main() {
  const files = process.argv.slice(2);
  if (files[0] === "--schemas") {
    if (files.length !== 2) {
      console.error("usage: node check.mjs --schemas SCHEMAS.json");
      process.exit(2);
    }
    return checkSchemas(files[1]);
  }
  if (files.length === 0) {
    console.error("usage: node check.mjs FILE.mcap [FILE.mcap ...] | --schemas SCHEMAS.json");
    process.exit(2);
  }
  const decompressHandlers = await loadDecompressHandlers();
  let failed = false;
  const out = [];
  for (const f of files) {
    const s = await checkFile(f, decompressHandlers);
    if (s.errors.length) failed = true;
    out.push(s);
  }
  process.stdout.write(JSON.stringify(out, null, 1) + "\n");
  process.exit(failed ? 1 : 0);
}

main().catch((err) => {
  console.error(`foxglove-check: ${err.stack || err}`);
  process.exit(1);
});
