#!/usr/bin/env node
// Third-party DBC check: loads docs/aarvis.dbc with the npm package `candied`
// (an independent DBC parser and decoder) and decodes the frames that
// aarvis::icd encoded (icd_dbc_vectors). Fails unless, for every frame,
//  - the DBC has the message at that ID with DLC 8,
//  - the DBC's signals are exactly the ones aarvis::icd decoded (same names),
//  - every signal's physical value equals aarvis::icd's decoded value
//    (within 1e-9 relative: the DBC multiplies by the factor, we divide by
//    the scale), and value-table names match,
//  - the C receiver library reads every signal as candied does,
//  - every bit the encoder set is covered by some DBC signal,
//  - every DBC message was exercised.
// With --log (frames of a recorded firmware log, icd_log_vectors: no
// aarvis::icd values), candied and the receiver library must read the same
// signal set and values, and every message aarvis sends must be on the log.
// Usage: node check_dbc.js DBC_FILE VECTORS_FILE NODE_MODULES_PARENT_DIR [--log]
'use strict';
const fs = require('fs');
const path = require('path');

const fromLog = process.argv.length === 6 && process.argv[5] === '--log';
if (process.argv.length !== 5 && !fromLog) {
  console.error('usage: check_dbc.js DBC_FILE VECTORS_FILE NODE_MODULES_PARENT_DIR [--log]');
  process.exit(2);
}
const [dbcFile, vectorsFile, modulesDir] = process.argv.slice(2, 5);
// Sent by the flight controller, so never on a log of aarvis's own frames.
const FC_MESSAGES = new Set(['COMMAND', 'TIME_SYNC']);
const { Dbc, Can } = require(path.join(path.resolve(modulesDir), 'node_modules', 'candied'));

const dbc = new Dbc();
const data = dbc.load(fs.readFileSync(dbcFile, 'ascii'));
const can = new Can();
can.database = data;

const byId = new Map();
for (const [, msg] of data.messages) byId.set(msg.id, msg);

let errors = 0;
let checked = 0;
const seen = new Set();
const fail = (line, text) => {
  errors += 1;
  if (errors <= 50) console.error(`${vectorsFile}:${line}: ${text}`);
};

const lines = fs.readFileSync(vectorsFile, 'utf8').split('\n');
lines.forEach((text, index) => {
  const line = index + 1;
  if (text.trim() === '') return;
  const v = JSON.parse(text);
  const msg = byId.get(v.id);
  if (!msg) return fail(line, `no DBC message with ID ${v.id} (${v.message})`);
  if (msg.name !== v.message) fail(line, `DBC names ID ${v.id} ${msg.name}, code says ${v.message}`);
  if (msg.dlc !== 8) fail(line, `${msg.name}: DBC DLC ${msg.dlc}, frames are 8 bytes`);
  seen.add(msg.name);

  // bit coverage: every bit set by the encoder lies in some DBC signal
  const covered = new Array(64).fill(false);
  for (const [, sig] of msg.signals) {
    if (sig.endian !== 'Intel') fail(line, `${msg.name}.${sig.name}: not little-endian (Intel)`);
    for (let b = sig.startBit; b < sig.startBit + sig.length; b++) covered[b] = true;
  }
  for (let b = 0; b < 64; b++) {
    if ((v.data[b >> 3] >> (b & 7)) & 1 && !covered[b]) {
      fail(line, `${msg.name}: bit ${b} is set by the encoder but in no DBC signal`);
    }
  }

  const bound = can.decode(can.createFrame(v.id, v.data));
  if (!bound) return fail(line, `candied did not decode ${msg.name}`);
  if (fromLog) {
    if (v.values !== undefined) return fail(line, 'a --log vector carries aarvis::icd values');
    const rxNames = new Set(Object.keys(v.rx || {}));
    for (const [name, sig] of bound.boundSignals) {
      if (!rxNames.delete(name)) {
        fail(line, `${msg.name}.${name}: in the DBC but not in the receiver library's table`);
        continue;
      }
      const rx = v.rx[name];
      if (!(Math.abs(rx - sig.value) <= 1e-9 * Math.max(1, Math.abs(rx)))) {
        fail(line, `${msg.name}.${name}: DBC decodes ${sig.value}, receiver library ${rx}`);
      }
      checked += 1;
    }
    for (const name of rxNames) fail(line, `${msg.name}.${name}: in the receiver library but not in the DBC`);
    return;
  }
  const expected = new Map(Object.entries(v.values));
  for (const [name, sig] of bound.boundSignals) {
    if (!expected.has(name)) {
      fail(line, `${msg.name}.${name}: in the DBC but not decoded by aarvis::icd`);
      continue;
    }
    const want = expected.get(name);
    expected.delete(name);
    // The C receiver library (firmware/icd/receiver) reads the same value.
    const rx = v.rx ? v.rx[name] : undefined;
    if (rx === undefined) fail(line, `${msg.name}.${name}: not in the receiver library's table`);
    else if (!(Math.abs(rx - sig.value) <= 1e-9 * Math.max(1, Math.abs(rx)))) {
      fail(line, `${msg.name}.${name}: DBC decodes ${sig.value}, receiver library ${rx}`);
    }
    const tol = 1e-9 * Math.max(1, Math.abs(want));
    if (!(Math.abs(sig.value - want) <= tol)) {
      fail(line, `${msg.name}.${name}: DBC decodes ${sig.value} (raw ${sig.rawValue}), aarvis::icd ${want}`);
    }
    checked += 1;
  }
  for (const name of expected.keys()) {
    fail(line, `${msg.name}.${name}: decoded by aarvis::icd but missing in the DBC`);
  }
  for (const [name, label] of Object.entries(v.names)) {
    const sig = bound.boundSignals.get(name);
    if (sig && sig.physValue !== label) {
      fail(line, `${msg.name}.${name}: DBC value table says "${sig.physValue}", aarvis::icd "${label}"`);
    }
  }
});

for (const [, msg] of data.messages) {
  if (fromLog && FC_MESSAGES.has(msg.name)) continue;
  if (!seen.has(msg.name)) {
    fail(0, `DBC message ${msg.name} (${msg.id}) has no ${fromLog ? 'frame on the log' : 'test vector'}`);
  }
}
if (errors > 0) {
  console.error(`check_dbc: ${errors} mismatches`);
  process.exit(1);
}
console.log(`check_dbc: ${seen.size} messages, ${checked} signal values agree (candied` +
            `${fromLog ? ' and the receiver library, on a recorded log' : ''})`);
