// A hostile neighbour on the board's link, built with node-mavlink (independent of our codec):
// for DURATION_S seconds it sends RATE datagrams per second to 127.0.0.1:PORT, in turn:
//   - ODOMETRY of system 42 that places the vehicle 100 m away, moving at 5 m/s (valid CRC);
//   - a ground station's HEARTBEAT (system 255) from this socket, not the flight controller's;
//   - one of those ODOMETRY frames cut at a random length;
//   - random bytes.
//   node flood.js NPM_PREFIX PORT DURATION_S RATE
// Prints key=value counts when done; exits non-zero only if it could not send.
'use strict';
const dgram = require('dgram');
const path = require('path');

const [prefix, portArg, durationArg, rateArg] = process.argv.slice(2);
const mav = require(path.join(prefix, 'node_modules', 'node-mavlink'));
const { common, minimal, MavLinkProtocolV2 } = mav;
const port = Number(portArg), durationS = Number(durationArg), rate = Number(rateArg);
if (!(port > 0) || !(durationS > 0) || !(rate > 0)) {
  console.error('usage: node flood.js NPM_PREFIX PORT DURATION_S RATE');
  process.exit(2);
}

function message(clazz, values) {
  const msg = new clazz();
  for (const f of clazz.FIELDS) {
    const v = values[f.source];
    if (v !== undefined) msg[f.name] = Array.isArray(v) ? [...v] : v;
  }
  return msg;
}

const forger = new MavLinkProtocolV2(42, 197);
const gcs = new MavLinkProtocolV2(255, 190);
let seq = 0;
function forgedOdometry() {
  return forger.serialize(message(common.Odometry, {
    time_usec: BigInt(Date.now()) * 1000n, x: 100, y: -100, z: -50, q: [1, 0, 0, 0],
    vx: 5, vy: 5, vz: 0, rollspeed: 0, pitchspeed: 0, yawspeed: 0,
    pose_covariance: Array(21).fill(0), velocity_covariance: Array(21).fill(0),
    frame_id: 1, child_frame_id: 12, reset_counter: 0, estimator_type: 3, quality: 100,
  }), seq++ & 0xff);
}
function gcsHeartbeat() {
  return gcs.serialize(message(minimal.Heartbeat, {
    custom_mode: 0, type: 6, autopilot: 8, base_mode: 0, system_status: 4, mavlink_version: 3,
  }), seq++ & 0xff);
}

const sock = dgram.createSocket('udp4');
const counts = { forged_odometry: 0, gcs_heartbeats: 0, truncated: 0, random: 0, send_errors: 0 };
const kinds = ['forged_odometry', 'gcs_heartbeats', 'truncated', 'random'];
let sent = 0;
const t0 = Date.now();
const perTick = Math.max(1, Math.round(rate / 100));  // 10 ms ticks
const timer = setInterval(() => {
  if (Date.now() - t0 >= durationS * 1000) {
    clearInterval(timer);
    sock.close(() => {
      for (const [k, v] of Object.entries(counts)) console.log(`${k}=${v}`);
    });
    return;
  }
  for (let i = 0; i < perTick; ++i) {
    const kind = kinds[sent++ % kinds.length];
    let bytes;
    if (kind === 'forged_odometry') bytes = forgedOdometry();
    else if (kind === 'gcs_heartbeats') bytes = gcsHeartbeat();
    else if (kind === 'truncated') {
      const full = forgedOdometry();
      bytes = full.subarray(0, 1 + Math.floor(Math.random() * (full.length - 1)));
    } else {
      bytes = Buffer.alloc(1 + Math.floor(Math.random() * 280));
      for (let j = 0; j < bytes.length; ++j) bytes[j] = Math.floor(Math.random() * 256);
    }
    counts[kind]++;
    sock.send(bytes, port, '127.0.0.1', (err) => { if (err) counts.send_errors++; });
  }
}, 10);
