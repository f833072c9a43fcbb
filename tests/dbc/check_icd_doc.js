#!/usr/bin/env node
// docs/icd.md against docs/aarvis.dbc, and the ICD's statements about DBC
// tools against the DBC tool itself (candied). Fails unless
//  - every signal row of a message table in docs/icd.md ("### NAME (offset
//    ..." sections) names a DBC signal of that message at the same start bit
//    and length, and every DBC signal but CRC/Counter is in the table;
//  - where the table has a "range" column, its first range "a .. b" (or
//    "±b", read as -b .. b) equals the DBC's [min|max];
//  - each candied behaviour docs/icd.md ("DBC tools") warns about still
//    happens, so the warning stays true (a newer candied that fixed one
//    fails here and the page must be updated);
//  - the page has the probe-frame section (origin, lever arm, NED).
// Usage: node check_icd_doc.js ICD_MD DBC_FILE NODE_MODULES_PARENT_DIR
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length !== 5) {
  console.error('usage: check_icd_doc.js ICD_MD DBC_FILE NODE_MODULES_PARENT_DIR');
  process.exit(2);
}
const [mdFile, dbcFile, modulesDir] = process.argv.slice(2);
const { Dbc, Can } = require(path.join(path.resolve(modulesDir), 'node_modules', 'candied'));
const data = new Dbc().load(fs.readFileSync(dbcFile, 'ascii'));
const byName = new Map();
for (const [, msg] of data.messages) byName.set(msg.name, msg);

let errors = 0;
let rows = 0;
const fail = (where, text) => {
  errors += 1;
  console.error(`${where}: ${text}`);
};

// ---- the message tables ---------------------------------------------------------
const number = (t) => Number(t.replace(/\u2212/g, '-'));
function parseRange(text) {
  const t = text.replace(/\u2212/g, '-').trim();
  let m = t.match(/^(-?[0-9.]+)\s*\.\.\s*(-?[0-9.]+)/);
  if (m) return [Number(m[1]), Number(m[2])];
  m = t.match(/^±\s*([0-9.]+)/);
  if (m) return [-Number(m[1]), Number(m[1])];
  return null;  // "as PlX", empty: nothing to compare
}

const lines = fs.readFileSync(mdFile, 'utf8').split('\n');
const documented = new Map();  // message -> Set of signal names in its table
let message = null;
let header = null;
lines.forEach((text, index) => {
  const where = `${mdFile}:${index + 1}`;
  const h = text.match(/^### ([A-Z_]+) \(offset/);
  if (h) {
    message = byName.get(h[1]) ? h[1] : null;
    if (!message) fail(where, `section ${h[1]} has no DBC message`);
    else documented.set(message, new Set());
    header = null;
    return;
  }
  if (/^#{1,3} /.test(text)) {
    message = null;
    return;
  }
  if (!message || !text.startsWith('|')) {
    if (!text.startsWith('|')) header = null;
    return;
  }
  const cells = text.split('|').slice(1, -1).map((c) => c.trim());
  if (header === null) {
    header = cells;
    return;
  }
  if (/^-+$/.test(cells[0])) return;
  const col = (name) => header.indexOf(name);
  if (col('bits') < 0 || col('signal') < 0) return;
  const names = cells[col('signal')].split(',').map((n) => n.trim()).filter((n) => n && n !== '—');
  if (names.length === 0) return;
  const bits = cells[col('bits')].match(/^(\d+)(?:[–-](\d+))?$/);
  if (!bits) return fail(where, `cannot read bits "${cells[col('bits')]}"`);
  const first = Number(bits[1]);
  const last = bits[2] === undefined ? first : Number(bits[2]);
  const width = (last - first + 1) / names.length;
  const msg = byName.get(message);
  names.forEach((name, i) => {
    rows += 1;
    documented.get(message).add(name);
    const sig = msg.signals.get(name);
    if (!sig) return fail(where, `${message}.${name} is not in the DBC`);
    if (sig.startBit !== first + i * width || sig.length !== width) {
      fail(where, `${message}.${name}: page says bits ${first + i * width}+${width}, ` +
                      `DBC ${sig.startBit}+${sig.length}`);
    }
    if (col('range') >= 0) {
      const r = parseRange(cells[col('range')]);
      if (r && (r[0] !== sig.min || r[1] !== sig.max)) {
        fail(where, `${message}.${name}: page range ${r[0]} .. ${r[1]}, DBC [${sig.min}|${sig.max}]`);
      }
    }
  });
});
for (const [name, msg] of byName) {
  const doc = documented.get(name);
  if (!doc) {
    fail(mdFile, `DBC message ${name} has no "### ${name} (offset" section`);
    continue;
  }
  for (const [sname] of msg.signals) {
    if (sname !== 'CRC' && sname !== 'Counter' && !doc.has(sname)) {
      fail(mdFile, `${name}.${sname} is in the DBC but not in the page's table`);
    }
  }
}

// ---- what the page says about candied -------------------------------------------
const can = new Can();
can.database = data;
const frameOf = (msgName, bytes) => ({ id: byName.get(msgName).id, bytes });
function decoded(msgName, bytes, extended = false, dlcBytes = 8) {
  const f = frameOf(msgName, bytes);
  return can.decode(can.createFrame(f.id, bytes.slice(0, dlcBytes), extended));
}
function expectSignal(what, bound, signal, field, want) {
  const got = bound ? bound.boundSignals.get(signal)[field] : undefined;
  if (got !== want) fail('candied', `${what}: page says ${JSON.stringify(want)}, candied gives ${JSON.stringify(got)}`);
}
const zero = () => [0, 0, 0, 0, 0, 0, 0, 0];
let b = zero();
b[1] = 0x70;  // State 7
expectSignal('DROGUE_POS State 7', decoded('DROGUE_POS', b), 'State', 'physValue', 'lost');
b = zero();
b[2] = 9;
expectSignal('COMMAND 9', decoded('COMMAND', b), 'Command', 'physValue', 'record-stop');
b[2] = 0;
expectSignal('COMMAND 0', decoded('COMMAND', b), 'Command', 'physValue', 'standby');
b = zero();
b[5] = 255;
expectSignal('InImage raw 255', decoded('DROGUE_CRITERIA', b), 'InImage', 'value', 100);
b = zero();
b[1] = 0x70;
expectSignal('DROGUE_RAW Source 7', decoded('DROGUE_RAW', b), 'Source', 'physValue', 'tracker');
b = zero();
b[6] = 0xFF;
b[7] = 0xFF;
expectSignal('Latency raw 65535', decoded('DROGUE_CRITERIA', b), 'Latency', 'physValue', '655.35 ms');
const ext = decoded('DROGUE_POS', zero(), true);
if (!ext || ext.name !== 'DROGUE_POS') fail('candied', 'page says an extended frame decodes as DROGUE_POS');
if (decoded('DROGUE_POS', zero(), false, 6) !== undefined) {
  fail('candied', 'page says a 6-byte DROGUE_POS decodes to nothing');
}

// ---- sections the page must keep ----------------------------------------------
const md = lines.join('\n');
const probe = md.split(/^## The probe frame$/m)[1];
if (!probe) fail(mdFile, 'no "## The probe frame" section');
else {
  const section = probe.split(/^## /m)[0];
  for (const word of ['**Origin**', '**lever arm**', '**NED**', '**Axes**']) {
    if (!section.includes(word)) fail(mdFile, `"The probe frame" does not state ${word}`);
  }
}

if (errors > 0) {
  console.error(`check_icd_doc: ${errors} mismatches`);
  process.exit(1);
}
console.log(`check_icd_doc: ${rows} documented signals agree with the DBC; candied behaves as documented`);
