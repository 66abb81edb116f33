// An estimator / flight controller built with node-mavlink (independent of our codec), for the
// time-of-validity test (tests/mavlink/time_of_validity_test.cpp): system 1, component 1 (PX4).
//   node timesync_sender.js NPM_PREFIX PORT CLOCK_OFFSET_S LATENCY_S
// Its clock is CLOCK_MONOTONIC (process.hrtime on Linux) + CLOCK_OFFSET_S. Every 10 ms it sends
// ODOMETRY valid LATENCY_S ago (time_usec = its clock then, in us) to 127.0.0.1:PORT; it answers
// TIMESYNC requests (tc1 = its clock in ns, ts1 echoed, addressed to the requester) and asks
// the board itself once a second. On SIGTERM prints key=value counts and exits 0.
'use strict';
const dgram = require('dgram');
const path = require('path');

const [prefix, portArg, offsetArg, latencyArg] = process.argv.slice(2);
const mav = require(path.join(prefix, 'node_modules', 'node-mavlink'));
const { common, minimal, MavLinkProtocolV2 } = mav;
const port = Number(portArg);
const offsetNs = BigInt(Math.round(Number(offsetArg) * 1e6)) * 1000n;  // exact to the microsecond
const latencyNs = BigInt(Math.round(Number(latencyArg) * 1e9));
if (!(port > 0) || !Number.isFinite(Number(offsetArg)) || !(Number(latencyArg) >= 0)) {
  console.error('usage: node timesync_sender.js NPM_PREFIX PORT CLOCK_OFFSET_S LATENCY_S');
  process.exit(2);
}
const clockNs = () => process.hrtime.bigint() + offsetNs;

function message(clazz, values) {
  const msg = new clazz();
  for (const f of clazz.FIELDS) {
    const v = values[f.source];
    if (v !== undefined) msg[f.name] = Array.isArray(v) ? [...v] : v;
  }
  return msg;
}
function snake(data, clazz) {
  const out = {};
  for (const f of clazz.FIELDS) out[f.source] = data[f.name];
  return out;
}

const px4 = new MavLinkProtocolV2(1, 1);
let seq = 0;
const sock = dgram.createSocket('udp4');
function send(clazz, values) {
  sock.send(px4.serialize(message(clazz, values), seq++ & 0xff), port, '127.0.0.1');
}

const counts = { odometry_sent: 0, timesync_answered: 0, timesync_requests_out: 0, timesync_answers_in: 0 };
let pendingTs1 = -1n;
const splitter = new mav.MavLinkPacketSplitter({}, { magicNumbers: mav.MSG_ID_MAGIC_NUMBER });
const parser = splitter.pipe(new mav.MavLinkPacketParser());
parser.on('data', (p) => {
  if (p.header.msgid !== common.TimeSync.MSG_ID) return;
  const t = snake(p.protocol.data(p.payload, common.TimeSync), common.TimeSync);
  if (BigInt(t.tc1) === 0n) {
    send(common.TimeSync, { tc1: clockNs(), ts1: BigInt(t.ts1), target_system: p.header.sysid, target_component: p.header.compid });
    counts.timesync_answered++;
  } else if (BigInt(t.ts1) === pendingTs1 && t.target_system === 1 && t.target_component === 1) {
    counts.timesync_answers_in++;
    pendingTs1 = -1n;
  }
});
sock.on('message', (msg) => splitter.write(msg));

sock.bind(0, '127.0.0.1', () => {
  send(minimal.Heartbeat, { custom_mode: 0, type: 2, autopilot: 12, base_mode: 0, system_status: 4, mavlink_version: 3 });
  setInterval(() => {
    const validNs = clockNs() - latencyNs;
    send(common.Odometry, {
      time_usec: validNs / 1000n, x: 0.5, y: -0.25, z: -1, q: [1, 0, 0, 0],
      vx: 0, vy: 0, vz: 0, rollspeed: 0, pitchspeed: 0, yawspeed: 0,
      pose_covariance: Array(21).fill(0), velocity_covariance: Array(21).fill(0),
      frame_id: 1, child_frame_id: 12, reset_counter: 0, estimator_type: 3, quality: 100,
    });
    counts.odometry_sent++;
  }, 10);
  setInterval(() => {
    pendingTs1 = clockNs();
    send(common.TimeSync, { tc1: 0n, ts1: pendingTs1, target_system: 1, target_component: 191 });
    counts.timesync_requests_out++;
  }, 1000);
});

process.on('SIGTERM', () => {
  for (const [k, v] of Object.entries(counts)) console.log(`${k}=${v}`);
  process.exit(0);
});
