// Reads an MCAP file with the format's reference library (@mcap/core, with @mcap/support's
// decompressors) twice: through its index (footer, summary, chunk and message indexes) and as a
// stream (every record, CRCs checked). Prints one JSON object: the header, per topic its schema,
// encodings and message count, and the first and last message of each topic decoded; exits 1 if the two
// readings disagree, a message's JSON does not parse, or a message on a topic of a Foxglove
// schema (foxglove.SceneUpdate, ...) does not validate against that schema as Foxglove
// publishes it (@foxglove/schemas).
// With PROBE_TOPIC and PROBE_TIME (log time, ns), the message of that topic and time is printed
// too, as "probe".
//   node read_mcap.mjs FILE.mcap [PROBE_TOPIC PROBE_TIME]
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import Ajv from "ajv";
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";

const foxgloveSchemas = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");
const [path, probeTopic, probeTime] = process.argv.slice(2);
let probe;
const decompressHandlers = await loadDecompressHandlers();
const file = await open(path, "r");
const readable = {
  size: async () => BigInt((await file.stat()).size),
  read: async (offset, size) => {
    const buffer = new Uint8Array(Number(size));
    await file.read(buffer, 0, Number(size), Number(offset));
    return buffer;
  },
};

const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const topics = {};
for (const channel of indexed.channelsById.values()) {
  const schema = indexed.schemasById.get(channel.schemaId);
  topics[channel.topic] = {
    schema: schema?.name, schemaEncoding: schema?.encoding, messageEncoding: channel.messageEncoding,
    metadata: Object.fromEntries(channel.metadata), count: 0, first: undefined, last: undefined,
    schemaProperties: Object.keys(JSON.parse(new TextDecoder().decode(schema.data)).properties ?? {}),
  };
}
const ajv = new Ajv({ strict: false, allErrors: false });
const validators = new Map();
const invalid = [];
const validatorOf = (schemaName) => {
  if (!schemaName?.startsWith("foxglove.")) return undefined;
  if (!validators.has(schemaName)) {
    const published = foxgloveSchemas[schemaName.slice("foxglove.".length)];
    if (!published) throw new Error(`${schemaName}: not a schema Foxglove publishes`);
    validators.set(schemaName, ajv.compile(published));
  }
  return validators.get(schemaName);
};
let lastTime = -1n;
let ordered = true;
for await (const message of indexed.readMessages({ validateCrcs: true })) {
  const topic = topics[indexed.channelsById.get(message.channelId).topic];
  topic.count += 1;
  if (message.logTime < lastTime) ordered = false;
  lastTime = message.logTime;
  const decoded = JSON.parse(new TextDecoder().decode(message.data));
  const validate = validatorOf(topic.schema);
  if (validate && !validate(decoded) && invalid.length < 5) {
    invalid.push(`${indexed.channelsById.get(message.channelId).topic}: ${ajv.errorsText(validate.errors)}`);
  }
  const seen = { logTime: message.logTime.toString(), sequence: message.sequence, decoded };
  if (topic.first === undefined) topic.first = seen;
  if (probeTopic === indexed.channelsById.get(message.channelId).topic && seen.logTime === probeTime) probe = seen;
  topic.last = seen;
}

// The same file as a stream: every record in file order, chunks decompressed and their CRCs
// checked, the data section's CRC in DataEnd and the summary's in the footer.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(await readFile(path));
const streamed = {};
let records = 0;
for (let record; (record = stream.nextRecord()); ) {
  records += 1;
  if (record.type === "Message") streamed[record.channelId] = (streamed[record.channelId] ?? 0) + 1;
}
const problems = [];
if (!stream.done()) problems.push("the stream reader did not reach the end of the file");
for (const [id, channel] of indexed.channelsById) {
  if ((streamed[id] ?? 0) !== topics[channel.topic].count) problems.push(`${channel.topic}: the index and the stream count differently`);
}
if (!ordered) problems.push("messages not in log-time order through the index");
problems.push(...invalid);
const statistics = indexed.statistics;
console.log(JSON.stringify({
  header: indexed.header, records, problems, topics, probe,
  statistics: statistics && { messageCount: statistics.messageCount.toString(), chunkCount: statistics.chunkCount },
  chunks: indexed.chunkIndexes.length,
  compression: [...new Set(indexed.chunkIndexes.map((c) => c.compression))],
}, null, 1));
await file.close();
process.exit(problems.length ? 1 : 0);
