// Decodes MAVLink arriving on a UDP port with node-mavlink (a decoder written
// elsewhere: github.com/ArduPilot/node-mavlink) and prints one JSON object a
// message. Used by tests/elements/test_mavlink_sink.cpp.
//   node decode.js PORT COUNT TIMEOUT_MS
// Prints "listening PORT" once bound; exits 0 after COUNT messages, 2 on timeout.
const dgram = require('dgram');
const { PassThrough } = require('stream');
const { createMavLinkStream, minimal, common } = require('node-mavlink');

const [port, count, timeout] = process.argv.slice(2).map(Number);
const registry = { ...minimal.REGISTRY, ...common.REGISTRY };
const input = new PassThrough();
const onCrcError = () => console.log(JSON.stringify({ crc_error: true }));
const reader = createMavLinkStream(input, { onCrcError });
let n = 0;
reader.on('data', (packet) => {
  const clazz = registry[packet.header.msgid];
  if (!clazz) return;
  const data = packet.protocol.data(packet.payload, clazz);
  const h = packet.header;
  console.log(JSON.stringify({ name: clazz.MSG_NAME, magic: h.magic, msgid: h.msgid, sysid: h.sysid,
    compid: h.compid, seq: h.seq, length: h.payloadLength, data },
  (k, v) => (typeof v === 'bigint' ? v.toString() : v)));
  if (++n >= count) process.exit(0);
});
const socket = dgram.createSocket('udp4');
socket.on('message', (msg) => input.write(msg));
socket.bind(port, '127.0.0.1', () => console.log('listening ' + socket.address().port));
setTimeout(() => process.exit(2), timeout);
