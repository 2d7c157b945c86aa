// Reads an MCAP file with the format's reference library (@mcap/core, with @mcap/support's
// decompressors) twice: through its index (footer, summary, chunk and message indexes) and as a
// stream (every record, CRCs checked). Prints one JSON object: the header, per topic its schema,
// encodings and message count, and the first and last message of each topic decoded; exits 1 if the two
// readings disagree or a message's JSON does not parse.
//   node read_mcap.mjs FILE.mcap
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { open, readFile } from "node:fs/promises";

const path = process.argv[2];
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
    schemaProperties: schema ? Object.keys(JSON.parse(new TextDecoder().decode(schema.data)).properties) : [],
  };
}
let lastTime = -1n;
let ordered = true;
for await (const message of indexed.readMessages({ validateCrcs: true })) {
  const topic = topics[indexed.channelsById.get(message.channelId).topic];
  topic.count += 1;
  if (message.logTime < lastTime) ordered = false;
  lastTime = message.logTime;
  const decoded = JSON.parse(new TextDecoder().decode(message.data));
  const seen = { logTime: message.logTime.toString(), sequence: message.sequence, decoded };
  if (topic.first === undefined) topic.first = seen;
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
const statistics = indexed.statistics;
console.log(JSON.stringify({
  header: indexed.header, records, problems, topics,
  statistics: statistics && { messageCount: statistics.messageCount.toString(), chunkCount: statistics.chunkCount },
  chunks: indexed.chunkIndexes.length,
  compression: [...new Set(indexed.chunkIndexes.map((c) => c.compression))],
}, null, 1));
await file.close();
process.exit(problems.length ? 1 : 0);
