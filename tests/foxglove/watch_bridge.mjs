// A Foxglove client (Foxglove's own @foxglove/ws-protocol client, on the ws package) of
// mpcde-foxglove-bridge: connects, subscribes to every channel as it is advertised, and after
// SECONDS prints one JSON object: the server's info, per topic its schema and the messages
// received (each data payload parsed as JSON; those of a Foxglove schema validated against the
// schema as Foxglove publishes it), and the answer to a malformed request sent on a second
// connection. Exits 1 if a message does not parse or validate.
//   node watch_bridge.mjs ws://HOST:PORT SECONDS
import wsProtocol from "@foxglove/ws-protocol";
import Ajv from "ajv";
import { createRequire } from "node:module";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package: its exports hang off the default
const [url, seconds] = process.argv.slice(2);
const foxgloveSchemas = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");
const ajv = new Ajv({ strict: false });
// Compiled before connecting: compiling on an advertisement would delay the subscriptions.
const validators = new Map(
  ["SceneUpdate", "FrameTransforms", "PointCloud"].map((name) => [`foxglove.${name}`, ajv.compile(foxgloveSchemas[name])]));
const problems = [];
const topics = {};
const byChannel = new Map();
const bySubscription = new Map();
let serverInfo;

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("error", (e) => problems.push(`client error: ${e.message}`));
client.on("serverInfo", (info) => { serverInfo = info; });
client.on("advertise", (channels) => {
  for (const channel of channels) {
    byChannel.set(channel.id, channel);
    topics[channel.topic] = { schemaName: channel.schemaName, encoding: channel.encoding, count: 0, last: undefined };
    bySubscription.set(client.subscribe(channel.id), channel);
    if (channel.schemaName.startsWith("foxglove.") && !validators.has(channel.schemaName)) {
      problems.push(`${channel.topic}: ${channel.schemaName} is not one this test validates`);
    }
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const channel = bySubscription.get(subscriptionId);
  if (!channel) { problems.push(`a message for subscription ${subscriptionId}, never made`); return; }
  const topic = topics[channel.topic];
  let decoded;
  try {
    decoded = JSON.parse(new TextDecoder().decode(data));
  } catch (e) {
    problems.push(`${channel.topic}: ${e.message}`);
    return;
  }
  const validate = validators.get(channel.schemaName);
  if (validate && !validate(decoded) && problems.length < 10) problems.push(`${channel.topic}: ${ajv.errorsText(validate.errors)}`);
  topic.count += 1;
  topic.last = { timestamp: timestamp.toString(), decoded };
});

// A second client that sends what is not the protocol: the bridge must answer with a status and
// go on serving the first.
const answers = [];
const rude = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
rude.on("open", () => { rude.send("{not json"); rude.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 99999 }] })); });
rude.on("message", (data, binary) => { if (!binary) answers.push(JSON.parse(data.toString())); });

setTimeout(() => {
  console.log(JSON.stringify({ serverInfo, topics, problems, answers: answers.filter((a) => a.op === "status") }, null, 1));
  client.close();
  rude.close();
  process.exit(problems.length ? 1 : 0);
}, Number(seconds) * 1000);
