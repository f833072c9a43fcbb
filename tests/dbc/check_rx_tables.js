#!/usr/bin/env node
// The receiver library's tables (icd_rx_tables) against docs/aarvis.dbc,
// loaded with candied. Fails unless every DBC message is a library message
// at ID 0x300 + offset with DLC 8 and the data ID its DBC comment states, and
// both have the same signals with the same start bit, length, signedness,
// factor and [min|max] (the library's raw range times its factor).
// Usage: node check_rx_tables.js DBC_FILE TABLES_JSON NODE_MODULES_PARENT_DIR
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length !== 5) {
  console.error('usage: check_rx_tables.js DBC_FILE TABLES_JSON NODE_MODULES_PARENT_DIR');
  process.exit(2);
}
const [dbcFile, tablesFile, modulesDir] = process.argv.slice(2);
const { Dbc } = require(path.join(path.resolve(modulesDir), 'node_modules', 'candied'));
const data = new Dbc().load(fs.readFileSync(dbcFile, 'ascii'));
const tables = JSON.parse(fs.readFileSync(tablesFile, 'utf8'));

let errors = 0;
let signals = 0;
const fail = (text) => {
  errors += 1;
  console.error(`check_rx_tables: ${text}`);
};
const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a), Math.abs(b));

const lib = new Map(tables.messages.map((m) => [m.name, m]));
for (const [name, msg] of data.messages) {
  const m = lib.get(name);
  if (!m) {
    fail(`DBC message ${name} is not in the library`);
    continue;
  }
  lib.delete(name);
  if (msg.id !== 0x300 + m.offset) fail(`${name}: DBC ID ${msg.id}, library 0x300 + ${m.offset}`);
  if (msg.dlc !== 8) fail(`${name}: DBC DLC ${msg.dlc}`);
  const id = (msg.description || '').match(/Data ID 0x([0-9A-F]{2})/);
  if (!id || parseInt(id[1], 16) !== m.data_id) {
    fail(`${name}: DBC comment data ID ${id ? id[1] : 'missing'}, library 0x${m.data_id.toString(16)}`);
  }
  const sigs = new Map(m.signals.map((s) => [s.name, s]));
  for (const [sname, sig] of msg.signals) {
    const s = sigs.get(sname);
    if (!s) {
      fail(`${name}.${sname} is in the DBC, not in the library`);
      continue;
    }
    sigs.delete(sname);
    signals += 1;
    const factor = s.num / s.den;
    const where = `${name}.${sname}`;
    if (sig.startBit !== s.start || sig.length !== s.length) {
      fail(`${where}: DBC bits ${sig.startBit}+${sig.length}, library ${s.start}+${s.length}`);
    }
    if (sig.signed !== s.signed) fail(`${where}: signedness differs`);
    if (sig.endian !== 'Intel') fail(`${where}: DBC not little-endian`);
    if (!close(sig.factor, factor) || sig.offset !== 0) {
      fail(`${where}: DBC factor ${sig.factor} offset ${sig.offset}, library ${s.num}/${s.den}`);
    }
    if (!close(sig.min, s.raw_min * factor) || !close(sig.max, s.raw_max * factor)) {
      fail(`${where}: DBC [${sig.min}|${sig.max}], library raw ${s.raw_min}..${s.raw_max}`);
    }
  }
  for (const sname of sigs.keys()) fail(`${name}.${sname} is in the library, not in the DBC`);
}
for (const name of lib.keys()) fail(`library message ${name} is not in the DBC`);
if (errors > 0) {
  console.error(`check_rx_tables: ${errors} mismatches`);
  process.exit(1);
}
console.log(`check_rx_tables: ${data.messages.size} messages, ${signals} signals agree with the DBC`);
