// The official Foxglove WebSocket client against a live ffteleop-view
// (docs/view.md, "Tests"). Two steps, run by tests/view/foxglove_client_test.sh:
//
//   node foxglove_client_test.mjs collect URL OUT.json SECONDS
//     FoxgloveClient (@foxglove/ws-protocol) over `ws` subscribes to every
//     advertised channel, decodes every message with the channel's advertised
//     schema (protobufjs, protobufjs/ext/descriptor) and writes what it got,
//     SECONDS after the first /slave/state (or /state) message.
//   node foxglove_client_test.mjs check OUT.json DESCRIPTOR_SET SLAVE.rec MASTER.rec
//     compares that with the recordings of the same run, read with protobufjs
//     (tests/clients/recording.mjs): every command or state message equals,
//     field for field, the sample its sender recorded with that seq (on both
//     domains: netem forwards samples unchanged); frame log times are the
//     samples' stamps; the states received are >= 90 % of the slave's over the
//     same stamps; /link delays are netem's; /netem/stats is netem's.
import { writeFileSync, readFileSync } from "node:fs";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { loadRoot, readRecording, samples, bySeq, OBJECT_OPTIONS } from "./recording.mjs";

const { FoxgloveClient } = wsProtocol;

const [mode, ...args] = process.argv.slice(2);
if (mode === "collect" && args.length === 3) {
  await collect(args[0], args[1], Number(args[2]));
} else if (mode === "check" && args.length === 4) {
  process.exit(check(...args) ? 0 : 1);
} else {
  console.error("usage: foxglove_client_test.mjs collect URL OUT.json SECONDS\n" +
    "       foxglove_client_test.mjs check OUT.json DESCRIPTOR_SET SLAVE.rec MASTER.rec");
  process.exit(2);
}

function collect(url, outPath, seconds) {
  const wsUrl = url.replace(/^http/, "ws");
  return new Promise((resolve) => {
    const started = Date.now();
    const client = new FoxgloveClient({ ws: new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
    const out = { url: wsUrl, serverInfo: null, channels: [], messages: {}, decodeErrors: [], statuses: [],
      firstStateAt: null, collectedMs: 0 };
    const subs = new Map();  // subscription id -> { topic, type }
    let timer = null, finished = false;
    const fail = (why) => {
      console.error("foxglove_client_test: " + why);
      process.exit(1);
    };
    const overall = setTimeout(() => fail("no state message within 30 s of connecting"), 30000);
    const finish = () => {
      finished = true;
      out.collectedMs = Date.now() - (out.firstStateAt || started);
      client.close();
      writeFileSync(outPath, JSON.stringify(out));
      const counts = Object.entries(out.messages).map(([t, m]) => t + " " + m.length).join(", ");
      console.log(`collected for ${(out.collectedMs / 1000).toFixed(1)} s: ${counts}`);
      resolve();
    };
    client.on("error", (e) => fail("client error: " + (e && e.message ? e.message : e)));
    client.on("close", () => { if (!finished) fail("the server closed the connection"); });
    client.on("serverInfo", (info) => { out.serverInfo = info; });
    client.on("status", (s) => out.statuses.push(s));
    client.on("advertise", (channels) => {
      for (const ch of channels) {
        out.channels.push({ id: ch.id, topic: ch.topic, encoding: ch.encoding, schemaName: ch.schemaName,
          schemaEncoding: ch.schemaEncoding });
        let type = null;
        try {
          if (ch.encoding !== "protobuf" || ch.schemaEncoding !== "protobuf") throw new Error("not protobuf");
          const set = descriptor.FileDescriptorSet.decode(Buffer.from(ch.schema, "base64"));
          type = protobuf.Root.fromDescriptor(set).lookupType(ch.schemaName);
        } catch (e) {
          out.decodeErrors.push(ch.topic + ": schema: " + e.message);
          continue;
        }
        out.messages[ch.topic] = [];
        subs.set(client.subscribe(ch.id), { topic: ch.topic, type });
      }
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const sub = subs.get(subscriptionId);
      if (!sub) return;
      let obj;
      try {
        obj = sub.type.toObject(sub.type.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)),
          OBJECT_OPTIONS);
      } catch (e) {
        out.decodeErrors.push(sub.topic + ": " + e.message);
        return;
      }
      obj._log_time = timestamp.toString();
      out.messages[sub.topic].push(obj);
      if (!out.firstStateAt && (sub.topic === "/slave/state" || sub.topic === "/state")) {
        out.firstStateAt = Date.now();
        clearTimeout(overall);
        timer = setTimeout(finish, seconds * 1000);
      }
    });
  });
}

function check(outPath, descPath, slaveRec, masterRec) {
  const got = JSON.parse(readFileSync(outPath, "utf8"));
  const root = loadRoot(descPath);
  const slave = readRecording(root, slaveRec);
  const master = readRecording(root, masterRec);
  let ok = true;
  const verdict = (pass, what) => {
    console.log((pass ? "ok   " : "FAIL ") + what);
    if (!pass) ok = false;
    return pass;
  };
  const topics = got.channels.map((c) => c.topic).sort();
  const twoDomains = topics.includes("/slave/state");
  const expected = (twoDomains ? ["/master/command", "/master/state", "/slave/command", "/slave/state"]
    : ["/command", "/state"]).concat(["/link", "/netem/stats", "/batch"]).sort();
  verdict(JSON.stringify(topics) === JSON.stringify(expected), "advertised channels: " + topics.join(" "));
  verdict(got.serverInfo && got.serverInfo.name === "ffteleop-view", "serverInfo names ffteleop-view");
  verdict(got.decodeErrors.length === 0, "every schema and message decodes with protobufjs" +
    (got.decodeErrors.length ? ": " + got.decodeErrors.slice(0, 3).join("; ") : ""));
  for (const c of got.channels) {
    const msgType = c.topic.endsWith("command") ? "ffteleop.record.ForceCommand"
      : c.topic.endsWith("state") ? "ffteleop.record.SlaveState"
        : c.topic === "/link" ? "ffteleop.view.LinkDelay"
          : c.topic === "/batch" ? "ffteleop.view.Batch" : "ffteleop.view.NetemStats";
    verdict(c.schemaName === msgType && c.encoding === "protobuf", `${c.topic}: schema ${c.schemaName}`);
  }

  // The recorded streams each channel must reproduce: what the sender sent
  // (netem forwards samples unchanged; the receivers' own recordings hold only
  // the samples their loops took, the newest of each tick).
  const commandsSent = samples(master, "command_sent"), statesSent = samples(slave, "state_sent");
  const streams = twoDomains ? {
    "/master/command": commandsSent,
    "/master/state": statesSent,
    "/slave/command": commandsSent,
    "/slave/state": statesSent,
  } : { "/command": commandsSent, "/state": statesSent };
  for (const [topic, recorded] of Object.entries(streams)) {
    const msgs = got.messages[topic] || [];
    if (!verdict(msgs.length > 0, `${topic}: ${msgs.length} messages received`)) continue;
    const index = bySeq(recorded);
    let missing = 0, different = 0, badStamp = 0, firstDiff = null;
    const missingSeqs = [];
    for (const m of msgs) {
      const { _log_time: logTime, ...sample } = m;
      if (logTime !== sample.stamp_ns) badStamp++;
      const rec = index.get(sample.stream_id + "/" + sample.seq);
      if (!rec) { missing++; missingSeqs.push(Number(sample.seq)); continue; }
      if (JSON.stringify(rec) !== JSON.stringify(sample)) {
        different++;
        if (!firstDiff) firstDiff = { received: sample, recorded: rec };
      }
    }
    verdict(badStamp === 0, `${topic}: every frame's log time is the sample's stamp_ns (${badStamp} not)`);
    const seqs = msgs.map((m) => Number(m.seq)), recSeqs = recorded.map((r) => Number(r.sample.seq));
    verdict(missing === 0, `${topic}: every message is a sample the sender recorded (${missing} of ${msgs.length} not found)`) ||
      console.log(`  received seqs ${Math.min(...seqs)}..${Math.max(...seqs)}, recorded ${Math.min(...recSeqs)}..` +
        `${Math.max(...recSeqs)} (${recorded.length}), not found ${Math.min(...missingSeqs)}..${Math.max(...missingSeqs)}`);
    verdict(different === 0, `${topic}: every message equals the sent sample field for field (${different} differ)`) ||
      console.log(JSON.stringify(firstDiff));
  }

  // /batch: the same samples, about 80 to a message. Every batched state and
  // command is the sent sample field for field, each batch's time is its
  // newest sample's stamp, and the batches hold the states /slave/state
  // delivered over the same span.
  const batches = got.messages["/batch"] || [];
  if (verdict(batches.length > 0, `/batch: ${batches.length} messages received`)) {
    const stateIndex = bySeq(statesSent), commandIndex = bySeq(commandsSent);
    let items = 0, notFound = 0, differ = 0, badTime = 0, firstDiff = null;
    const batchedStates = new Set();
    for (const b of batches) {
      let newest = null;
      const compare = (list, index) => {
        for (const sample of list || []) {
          items++;
          const t = BigInt(sample.stamp_ns);
          if (newest === null || t > newest) newest = t;
          const rec = index.get(sample.stream_id + "/" + sample.seq);
          if (!rec) { notFound++; continue; }
          if (JSON.stringify(rec) !== JSON.stringify(sample)) {
            differ++;
            if (!firstDiff) firstDiff = { received: sample, recorded: rec };
          }
        }
      };
      compare(b.slave_states, stateIndex);
      compare(b.master_commands, commandIndex);
      for (const l of b.link || []) {
        const t = BigInt(l.stamp_ns);
        if (newest === null || t > newest) newest = t;
      }
      for (const st of b.slave_states || []) batchedStates.add(st.stream_id + "/" + st.seq);
      if (newest !== null && String(newest) !== String(b._log_time)) badTime++;
    }
    verdict(items > 0 && notFound === 0 && differ === 0,
      `/batch: every batched state and command equals the sent sample (${items} samples, ${notFound} not ` +
      `found, ${differ} differ)`) || console.log(JSON.stringify(firstDiff));
    verdict(badTime === 0, `/batch: every batch's time is its newest sample's stamp (${badTime} not)`);
    const direct = (got.messages[twoDomains ? "/slave/state" : "/state"] || []).map((m) => m.stream_id + "/" + m.seq);
    const inBatch = direct.filter((k) => batchedStates.has(k)).length;
    verdict(direct.length > 0 && inBatch >= 0.9 * direct.length,
      `/batch: holds ${inBatch} of the ${direct.length} states /slave/state delivered (>= 90 %)`);
  }

  // The state rate: messages received vs the slave's distinct seqs over the
  // same stamp interval.
  const stateTopic = twoDomains ? "/slave/state" : "/state";
  const st = got.messages[stateTopic] || [];
  if (st.length > 1) {
    const stamps = st.map((m) => BigInt(m.stamp_ns));
    const lo = stamps.reduce((a, b) => (b < a ? b : a)), hi = stamps.reduce((a, b) => (b > a ? b : a));
    const recSeqs = new Set(samples(slave, "state_sent").filter((s) => {
      const t = BigInt(s.sample.stamp_ns);
      return t >= lo && t <= hi;
    }).map((s) => s.sample.stream_id + "/" + s.sample.seq));
    const gotSeqs = new Set(st.map((m) => m.stream_id + "/" + m.seq));
    const span = Number(hi - lo) / 1e9;
    const ratio = gotSeqs.size / recSeqs.size;
    verdict(span >= 3, `${stateTopic}: stamps span ${span.toFixed(2)} s (>= 3 s)`);
    verdict(ratio >= 0.9, `${stateTopic}: ${gotSeqs.size} distinct states received of the slave's ${recSeqs.size} ` +
      `over the same stamps (${(100 * ratio).toFixed(1)} %, >= 90 %): ${(gotSeqs.size / span).toFixed(0)}/s received, ` +
      `slave ${(recSeqs.size / span).toFixed(0)}/s`);
    verdict(gotSeqs.size === st.length, `${stateTopic}: no state twice (${st.length - gotSeqs.size} duplicates)`);
  }

  // /link: the delays netem adds (delay 100ms each way on one host).
  const link = got.messages["/link"] || [];
  for (const dir of ["LINK_FORWARD", "LINK_BACKWARD"]) {
    const d = link.filter((m) => m.direction === dir).map((m) => m.one_way_delay_s * 1e3).sort((a, b) => a - b);
    if (!verdict(d.length > 100, `/link ${dir}: ${d.length} delays`)) continue;
    const median = d[Math.floor(d.length / 2)];
    const lowEnough = twoDomains ? median >= 99 && median < 150 : median >= 0 && median < 50;
    verdict(lowEnough, `/link ${dir}: median one-way delay ${median.toFixed(2)} ms ` +
      (twoDomains ? "(netem's 100 ms, < 150 ms)" : "(< 50 ms)"));
  }
  const netem = got.messages["/netem/stats"] || [];
  if (twoDomains) {
    for (const dir of ["LINK_FORWARD", "LINK_BACKWARD"]) {
      const n = netem.filter((m) => m.direction === dir);
      verdict(n.length >= 2 && n.every((m) => m.spec.includes("delay 100ms")),
        `/netem/stats ${dir}: ${n.length} messages, spec '${n.length ? n[0].spec : ""}'`);
      if (n.length >= 2) {
        verdict(BigInt(n[n.length - 1].forwarded) > BigInt(n[0].forwarded),
          `/netem/stats ${dir}: forwarded grows (${n[0].forwarded} -> ${n[n.length - 1].forwarded})`);
      }
    }
  }
  console.log(ok ? "foxglove_client_test: all checks passed" : "foxglove_client_test: FAILED");
  return ok;
}
