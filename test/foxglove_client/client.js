// A Foxglove WebSocket protocol client made of Foxglove's own npm packages:
// @foxglove/ws-protocol's FoxgloveClient over the `ws` socket, and the ROS 2
// decoders @foxglove/rosmsg (the ros2msg schema) + @foxglove/rosmsg2-serialization (CDR).
//
//   node client.js URL SECONDS TOPIC...
//
// Prints one JSON object a line: {"event":"advertise","channels":[...]} for each
// advertisement, {"event":"message","topic":...,"timestamp":"ns","msg":{...}} for each
// message of the TOPICs it subscribes to, {"event":"time","time":"ns"} for server time
// (at most one a second), {"event":"done"} after SECONDS. With PAUSE_AFTER_S set, the
// socket stops being read after that many seconds (a stalled client), and the process
// stays alive until SECONDS. With PUBLISH='{"topic":...,"message":{...}}' set, it
// advertises that topic (cdr, the type and schema the server advertised for it) and sends
// the message, encoded by MessageWriter, every 0.2 s (the protocol's client publish).
// With CALL='{"service":...,"request":{...}}' set, it calls that advertised service once
// and prints {"event":"serviceResponse","msg":{...}} or {"event":"serviceCallFailure",...}.
// With PARAMS='{"set":[{"name":...,"value":...}],"get":[names]}' set, it sets those
// parameters, then gets those named, printing each parameterValues and status message.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");
const WebSocket = require("ws");

const [url, seconds, ...wanted] = process.argv.slice(2);
const out = (obj) => process.stdout.write(
  JSON.stringify(obj, (_, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n");

// Both subprotocols: the SDK's server speaks foxglove.sdk.v1, this client's own is
// foxglove.websocket.v1; the messages are the same.
const ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const channels = new Map();   // subscription id -> {topic, reader}
let lastTime = 0n;

client.on("error", (e) => out({ event: "error", error: String(e && e.message || e) }));
client.on("serverInfo", (info) => out({ event: "serverInfo", name: info.name,
  capabilities: info.capabilities, protocol: ws.protocol }));
client.on("advertise", (list) => {
  out({ event: "advertise", channels: list.map((c) => ({ id: c.id, topic: c.topic,
    encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding,
    schema: c.schema })) });
  for (const c of list) {
    if (publish && c.topic === publish.topic) startPublishing(c);
    if (!wanted.includes(c.topic)) continue;
    const reader = new MessageReader(parse(c.schema, { ros2: true }));
    channels.set(client.subscribe(c.id), { topic: c.topic, reader });
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const ch = channels.get(subscriptionId);
  if (!ch) return;
  out({ event: "message", topic: ch.topic, timestamp, msg: ch.reader.readMessage(data) });
});
client.on("time", ({ timestamp }) => {
  if (timestamp - lastTime >= 1000000000n || lastTime === 0n) {
    lastTime = timestamp;
    out({ event: "time", time: timestamp });
  }
});
const publish = process.env.PUBLISH ? JSON.parse(process.env.PUBLISH) : null;
function startPublishing(c) {
  const writer = new MessageWriter(parse(c.schema, { ros2: true }));
  const id = client.advertise({ topic: c.topic, encoding: "cdr", schemaName: c.schemaName,
    schema: c.schema, schemaEncoding: "ros2msg" });
  const data = writer.writeMessage(publish.message);
  setInterval(() => client.sendMessage(id, data), 200);
  out({ event: "publishing", topic: c.topic, bytes: data.length });
}
const call = process.env.CALL ? JSON.parse(process.env.CALL) : null;
let responseReader = null;
client.on("advertiseServices", (services) => {
  out({ event: "advertiseServices", services: services.map((s) => ({ id: s.id, name: s.name,
    type: s.type })) });
  const s = call && services.find((x) => x.name === call.service);
  if (!s) return;
  const req = s.request ? s.request.schema : s.requestSchema;
  const res = s.response ? s.response.schema : s.responseSchema;
  responseReader = new MessageReader(parse(res, { ros2: true }));
  const data = new MessageWriter(parse(req, { ros2: true })).writeMessage(call.request);
  client.sendServiceCallRequest({ serviceId: s.id, callId: 1, encoding: "cdr", data });
});
client.on("serviceCallResponse", ({ data }) => out({ event: "serviceResponse",
  msg: responseReader.readMessage(data) }));
client.on("serviceCallFailure", (f) => out({ event: "serviceCallFailure", message: f.message }));
const params = process.env.PARAMS ? JSON.parse(process.env.PARAMS) : null;
client.on("serverInfo", () => {
  if (!params) return;
  if (params.set) client.setParameters(params.set, "set");
  setTimeout(() => client.getParameters(params.get || [], "get"), 500);
});
client.on("parameterValues", ({ parameters, id }) => out({ event: "parameterValues", id,
  parameters }));
client.on("status", ({ level, message }) => out({ event: "status", level, message }));
client.on("close", (e) => out({ event: "close", code: e && e.code }));

if (process.env.PAUSE_AFTER_S) {
  setTimeout(() => { ws._socket.pause(); out({ event: "paused" }); },
             Number(process.env.PAUSE_AFTER_S) * 1000);
}
setTimeout(() => { out({ event: "done" }); process.exit(0); }, Number(seconds) * 1000);
