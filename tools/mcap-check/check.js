#!/usr/bin/env node
// Independent check of MCAP files with Foxglove's reference reader (@mcap/core): reads each with
// the indexed reader (footer, summary, chunk and message indexes) and with the streaming reader
// (every record from the start, chunk CRCs checked), and prints one line of JSON per file:
//   {"file", "profile", "library", "schemas": [...], "channels": [...],
//    "messageCountByTopic": {...}, "messageCount", "firstLogTimeNs", "lastLogTimeNs",
//    "chunkCount", "stream": {"messageCountByTopic", "messageCount", "recordCounts"}}
// Exits 1 (a line on stderr per bad file) when either reader fails on a file, or when the two
// readers, the Statistics record and the log-time order of the indexed reader disagree.
//   node tools/mcap-check/check.js FILE.mcap [FILE.mcap ...]
// Install its packages first: tools/setup (npm ci in tools/mcap-check).
import { open } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";

function fail(message) {
  process.stderr.write(`mcap-check: ${message}\n`);
  process.exit(1);
}

function countByTopic(counts, channelsById, channelId) {
  const channel = channelsById.get(channelId);
  if (channel == undefined) {
    throw new Error(`message on channel ${channelId}, which has no Channel record`);
  }
  counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
}

async function readIndexed(path) {
  const handle = await open(path, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
    const messageCountByTopic = {};
    for (const channel of [...reader.channelsById.values()].sort((a, b) => a.id - b.id)) {
      messageCountByTopic[channel.topic] = 0;
    }
    let messageCount = 0;
    let first;
    let last;
    for await (const message of reader.readMessages({ validateCrcs: true })) {
      countByTopic(messageCountByTopic, reader.channelsById, message.channelId);
      if (last != undefined && message.logTime < last) {
        throw new Error(`indexed reader yielded log time ${message.logTime} after ${last}`);
      }
      first ??= message.logTime;
      last = message.logTime;
      ++messageCount;
    }
    const statistics = reader.statistics;
    if (statistics == undefined) {
      throw new Error("the summary has no Statistics record");
    }
    if (statistics.messageCount !== BigInt(messageCount)) {
      throw new Error(`Statistics says ${statistics.messageCount} messages, the index gave ${messageCount}`);
    }
    if (statistics.chunkCount !== reader.chunkIndexes.length) {
      throw new Error(`Statistics says ${statistics.chunkCount} chunks, the summary indexes ${reader.chunkIndexes.length}`);
    }
    if (messageCount > 0 && (statistics.messageStartTime !== first || statistics.messageEndTime !== last)) {
      throw new Error("Statistics' message start/end time differ from the messages'");
    }
    for (const [channelId, count] of statistics.channelMessageCounts) {
      const topic = reader.channelsById.get(channelId)?.topic;
      if (messageCountByTopic[topic] !== Number(count)) {
        throw new Error(`Statistics says ${count} messages on channel ${channelId}, the index gave ${messageCountByTopic[topic]}`);
      }
    }
    return {
      profile: reader.header.profile,
      library: reader.header.library,
      schemas: [...reader.schemasById.values()]
        .sort((a, b) => a.id - b.id)
        .map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, dataBytes: s.data.byteLength })),
      channels: [...reader.channelsById.values()]
        .sort((a, b) => a.id - b.id)
        .map((c) => ({ id: c.id, topic: c.topic, schemaId: c.schemaId, messageEncoding: c.messageEncoding })),
      messageCountByTopic,
      messageCount,
      firstLogTimeNs: first?.toString() ?? null,
      lastLogTimeNs: last?.toString() ?? null,
      chunkCount: reader.chunkIndexes.length,
    };
  } finally {
    await handle.close();
  }
}

async function readStream(path) {
  const reader = new McapStreamReader({ validateCrcs: true });
  const channelsById = new Map();
  const messageCountByTopic = {};
  const recordCounts = {};
  let messageCount = 0;
  const handle = await open(path, "r");
  try {
    for await (const data of handle.createReadStream({ highWaterMark: 64 * 1024 })) {
      reader.append(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      for (let record; (record = reader.nextRecord()); ) {
        recordCounts[record.type] = (recordCounts[record.type] ?? 0) + 1;
        if (record.type === "Channel") {
          channelsById.set(record.id, record);
        } else if (record.type === "Message") {
          countByTopic(messageCountByTopic, channelsById, record.channelId);
          ++messageCount;
        }
      }
    }
  } finally {
    await handle.close();
  }
  if (!reader.done()) {
    throw new Error(`the file ends before its footer (${reader.bytesRemaining()} bytes unparsed)`);
  }
  return { messageCountByTopic, messageCount, recordCounts };
}

async function check(path) {
  const summary = { file: path, ...(await readIndexed(path)) };
  summary.stream = await readStream(path);
  for (const [topic, count] of Object.entries(summary.stream.messageCountByTopic)) {
    if (summary.messageCountByTopic[topic] !== count) {
      throw new Error(`the streaming reader found ${count} messages on ${topic}, the indexed reader ${summary.messageCountByTopic[topic]}`);
    }
  }
  if (summary.stream.messageCount !== summary.messageCount) {
    throw new Error(`the streaming reader found ${summary.stream.messageCount} messages, the indexed reader ${summary.messageCount}`);
  }
  return summary;
}

const paths = process.argv.slice(2);
if (paths.length === 0) {
  fail("usage: node tools/mcap-check/check.js FILE.mcap [FILE.mcap ...]");
}
let failed = false;
for (const path of paths) {
  try {
    process.stdout.write(`${JSON.stringify(await check(path))}\n`);
  } catch (error) {
    process.stderr.write(`mcap-check: ${path}: ${error.message}\n`);
    failed = true;
  }
}
process.exit(failed ? 1 : 0);
