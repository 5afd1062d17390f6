// Independent check of a recording with the MCAP reference reader (@mcap/core, tests/js/package.json).
//
//   node tests/js/mcap_check.mjs FILE               a complete file: McapIndexedReader (footer,
//                                                   summary, chunk and message indexes), and a
//                                                   McapStreamReader pass that must reach the end
//   node tests/js/mcap_check.mjs --truncated FILE   a file without footer (a killed recorder):
//                                                   McapStreamReader only, up to the damage
//
// Prints a JSON summary to stdout: per topic message count, first/last logTime (as strings: they
// are 64-bit), schema name/encoding, message encoding and the parsed first message. Every "json"
// message must parse. Exits 1 on any error (message on stderr), 2 on bad usage.
import { createReadStream } from "node:fs";
import { open } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const args = process.argv.slice(2);
const truncatedMode = args.includes("--truncated");
const files = args.filter((a) => a !== "--truncated");
if (files.length !== 1) {
  process.stderr.write("usage: node mcap_check.mjs [--truncated] FILE\n");
  process.exit(2);
}
const file = files[0];

// Per-topic summary built from the channels and schemas as records arrive.
class Summary {
  constructor() {
    this.topics = {};
    this.messageCount = 0;
  }

  add(message, channel, schema) {
    if (!channel) throw new Error(`message on unknown channel ${message.channelId}`);
    let text;
    let parsed;
    if (channel.messageEncoding === "json") {
      text = new TextDecoder("utf-8", { fatal: true }).decode(message.data);
      try {
        parsed = JSON.parse(text);
      } catch (e) {
        throw new Error(`${channel.topic}: message at logTime ${message.logTime} is not JSON: ${e.message}`);
      }
    }
    let t = this.topics[channel.topic];
    if (!t) {
      t = this.topics[channel.topic] = {
        channelId: channel.id,
        count: 0,
        firstLogTime: message.logTime,
        lastLogTime: message.logTime,
        schemaName: schema ? schema.name : "",
        schemaEncoding: schema ? schema.encoding : "",
        messageEncoding: channel.messageEncoding,
        firstMessage: parsed ?? null,
      };
    }
    t.count += 1;
    if (message.logTime < t.firstLogTime) t.firstLogTime = message.logTime;
    if (message.logTime > t.lastLogTime) t.lastLogTime = message.logTime;
    this.messageCount += 1;
  }
}

// Every record of the file through McapStreamReader (it validates chunk CRCs by default).
async function streamRead(path) {
  const reader = new McapStreamReader();
  const schemas = new Map();
  const channels = new Map();
  const summary = new Summary();
  let header;
  const drain = () => {
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "Header") header = r;
      else if (r.type === "Schema") schemas.set(r.id, r);
      else if (r.type === "Channel") channels.set(r.id, r);
      else if (r.type === "Message") {
        const channel = channels.get(r.channelId);
        summary.add(r, channel, channel ? schemas.get(channel.schemaId) : undefined);
      }
    }
  };
  for await (const chunk of createReadStream(path)) {
    if (reader.done()) break;
    reader.append(new Uint8Array(chunk.buffer, chunk.byteOffset, chunk.byteLength));
    drain();
  }
  return { header, summary, complete: reader.done() };
}

async function indexedRead(path) {
  const fh = await open(path, "r");
  try {
    const { size } = await fh.stat();
    // The random-access interface McapIndexedReader wants: size() and read(offset, length).
    const readable = {
      size: async () => BigInt(size),
      read: async (offset, length) => {
        const buf = new Uint8Array(Number(length));
        const { bytesRead } = await fh.read(buf, 0, buf.byteLength, Number(offset));
        if (bytesRead !== buf.byteLength) throw new Error(`short read at byte ${offset}`);
        return buf;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable });
    const summary = new Summary();
    for await (const m of reader.readMessages()) {
      const channel = reader.channelsById.get(m.channelId);
      summary.add(m, channel, channel ? reader.schemasById.get(channel.schemaId) : undefined);
    }
    return { reader, summary };
  } finally {
    await fh.close();
  }
}

const bigintAsString = (_key, value) => (typeof value === "bigint" ? value.toString() : value);

try {
  let out;
  if (truncatedMode) {
    const { header, summary, complete } = await streamRead(file);
    if (!header) throw new Error("no Header record");
    out = {
      file,
      reader: "McapStreamReader",
      complete,
      profile: header.profile,
      library: header.library,
      messageCount: summary.messageCount,
      topics: summary.topics,
    };
  } else {
    const { reader, summary } = await indexedRead(file);
    const stats = reader.statistics;
    if (!stats) throw new Error("no Statistics record in the summary");
    if (stats.messageCount !== BigInt(summary.messageCount)) {
      throw new Error(`Statistics say ${stats.messageCount} messages, the indexes gave ${summary.messageCount}`);
    }
    if (stats.chunkCount !== reader.chunkIndexes.length) {
      throw new Error(`Statistics say ${stats.chunkCount} chunks, the summary has ${reader.chunkIndexes.length} ChunkIndex records`);
    }
    const linear = await streamRead(file);
    if (!linear.complete) throw new Error("McapStreamReader did not reach the closing magic");
    if (linear.summary.messageCount !== summary.messageCount) {
      throw new Error(`McapStreamReader read ${linear.summary.messageCount} messages, McapIndexedReader ${summary.messageCount}`);
    }
    out = {
      file,
      reader: "McapIndexedReader",
      complete: true,
      profile: reader.header.profile,
      library: reader.header.library,
      messageCount: summary.messageCount,
      statistics: {
        messageCount: stats.messageCount,
        schemaCount: stats.schemaCount,
        channelCount: stats.channelCount,
        chunkCount: stats.chunkCount,
        messageStartTime: stats.messageStartTime,
        messageEndTime: stats.messageEndTime,
        channelMessageCounts: Object.fromEntries(stats.channelMessageCounts),
      },
      topics: summary.topics,
    };
  }
  process.stdout.write(JSON.stringify(out, bigintAsString, 2) + "\n");
} catch (e) {
  process.stderr.write(`mcap_check: ${file}: ${e && e.message ? e.message : e}\n`);
  process.exit(1);
}
