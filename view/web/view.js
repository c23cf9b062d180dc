// The built-in page of ffteleop-view (docs/view.md, "Web page").
//
// This one file runs twice: as the page's script and as its Web Worker.
// - The worker connects to the Foxglove WebSocket endpoint of the port that
//   served the page (subprotocol foxglove.websocket.v1), subscribes to the
//   command, state, link and netem channels it knows, decodes their protobuf
//   payloads with protobuf_decode.js from the advertised FileDescriptorSets
//   and decimates the 1 kHz streams into fixed-size ring buffers (one row per
//   BUCKET_S of sample time holding the bucket's newest sample; the link
//   delays the bucket's largest), so memory stays bounded however long it
//   runs. Thousands of WebSocket messages a second are handled off the page's
//   thread, which only draws.
// - The page draws the last WINDOW_S seconds with uPlot on
//   requestAnimationFrame: the worker sends the window's rows about every
//   FRAME_MS while data arrives, and the page draws the newest at the next
//   animation frame (a frame not drawn by then is superseded).
//
// For tests: window.ffteleopView = { frames, last: { state, command, link,
// netem }, ... }, `last` being the newest rows of the frame last drawn (stamps
// and 64-bit ids as strings).
(function () {
  "use strict";

  const WINDOW_S = 10;        // the plots' time window
  const BUCKET_S = 0.02;      // one ring row per 20 ms of sample time (500 per window)
  const RING_ROWS = 1000;     // 20 s of rows: the window and a margin
  const STATUS_NAMES = ["ACTIVE", "SAFE_HOLD", "FAULT"];
  // A frame at most every 16 ms (one per animation frame at 60 Hz): /batch
  // arrives every 20 ms, and a longer period would skip every other batch.
  const FRAME_MS = 16;

  if (typeof window === "undefined" && typeof importScripts === "function") {
    worker();
  } else {
    page();
  }

  // ===========================================================================
  // The worker: connection, decoding, ring buffers.
  function worker() {
    importScripts("protobuf_decode.js");
    const PD = self.ProtobufDecode;

    // Columns: 0 is the time (seconds since the connection's first sample),
    // the others values; NaN is "no value" (a gap in the plot).
    class Ring {
      constructor(columns, rows) {
        this.cols = [];
        for (let i = 0; i < columns; ++i) this.cols.push(new Float64Array(rows));
        this.rows = rows;
        this.start = 0;
        this.count = 0;
      }
      clear() {
        this.start = 0;
        this.count = 0;
      }
      lastIndex() {
        return (this.start + this.count - 1) % this.rows;
      }
      lastTime() {
        return this.count ? this.cols[0][this.lastIndex()] : -Infinity;
      }
      // The row for a sample at time t: the newest row when t falls in its
      // bucket, else a new row (the oldest dropped when full); -1 for a
      // sample older than the newest row's bucket.
      rowFor(t) {
        if (this.count) {
          const lastT = this.lastTime();
          const bucket = Math.floor(t / BUCKET_S), lastBucket = Math.floor(lastT / BUCKET_S);
          if (bucket === lastBucket) {
            const i = this.lastIndex();
            if (t > lastT) this.cols[0][i] = t;
            return i;
          }
          if (bucket < lastBucket) return -1;
        }
        let i;
        if (this.count < this.rows) {
          i = (this.start + this.count) % this.rows;
          this.count++;
        } else {
          i = this.start;
          this.start = (this.start + 1) % this.rows;
        }
        this.cols[0][i] = t;
        for (let c = 1; c < this.cols.length; ++c) this.cols[c][i] = NaN;
        return i;
      }
      // Plain arrays (uPlot's data, null for no value) of the rows with time >= tMin.
      arrays(tMin) {
        const out = this.cols.map(() => []);
        for (let k = 0; k < this.count; ++k) {
          const i = (this.start + k) % this.rows;
          if (this.cols[0][i] < tMin) continue;
          for (let c = 0; c < this.cols.length; ++c) {
            const v = this.cols[c][i];
            out[c].push(Number.isNaN(v) ? null : v);
          }
        }
        return out;
      }
    }

    // state: t, x, ẋ, Fm, Fd, Fc, Fh (the newest command's), status
    const S = { x: 1, v: 2, fm: 3, fd: 4, fc: 5, fh: 6, status: 7 };
    const stateRing = new Ring(8, RING_ROWS);
    // link: t, forward delay [ms], backward delay [ms] (each the bucket's largest)
    const linkRing = new Ring(3, RING_ROWS);
    // netem: t, forward dropped, backward dropped (cumulative)
    const netemRing = new Ring(3, 600);

    const hold = { fh: NaN, fwdDelay: NaN, bwdDelay: NaN, fwdDrop: NaN, bwdDrop: NaN };
    const last = { state: null, command: null, link: null, netem: null };
    let t0 = null;  // BigInt stamp of the connection's first sample
    let dirty = false;
    const stats = { messages: 0, decodeErrors: 0, connected: false, connections: 0, flushes: 0, rates: {}, rate: 0,
      sampleRate: 0, channels: [], server: "" };
    const counts = {};

    function rel(stampNs) {
      if (t0 === null) t0 = stampNs;
      return Number(stampNs - t0) / 1e9;
    }
    const str = (v) => (typeof v === "bigint" ? v.toString() : String(v));
    const num = (v) => (typeof v === "bigint" ? Number(v) : v);
    const isForward = (d) => d === "LINK_FORWARD" || d === 1;
    function statusIndex(s) {
      if (typeof s === "number") return s;
      const i = STATUS_NAMES.indexOf(String(s).replace(/^STATUS_/, ""));
      return i < 0 ? NaN : i;
    }

    // Falling behind: a worker slower than the streams (a starved machine, a
    // browser still starting) reads the queues of this connection ever
    // later. The lag is this host's clock minus the state's stamp, less the
    // smallest lag seen on the connection (so a constant clock offset between
    // hosts cancels); more than BEHIND_MS for a second drops the queues by
    // reconnecting at once (at most every FLUSH_EVERY_MS).
    const BEHIND_MS = 2000, FLUSH_EVERY_MS = 10000;
    let baselineMs = Infinity, behindSince = null, lastFlush = -Infinity;
    function checkLag(stamp) {
      const now = Date.now();
      const lag = Number(BigInt(now) * 1000000n - stamp) / 1e6;
      if (lag < baselineMs) baselineMs = lag;
      if (lag - baselineMs <= BEHIND_MS) {
        behindSince = null;
      } else if (behindSince === null) {
        behindSince = now;
      } else if (now - behindSince > 1000 && now - lastFlush > FLUSH_EVERY_MS && ws) {
        lastFlush = now;
        stats.flushes++;
        const old = ws;
        ws = null;  // from now on its messages are dropped unread
        stats.connected = false;
        old.close();
        retryMs = 0;  // reconnect at once
        scheduleReconnect();
      }
    }
    function onState(msg, stamp) {
      checkLag(stamp);
      const t = rel(stamp);
      const i = stateRing.rowFor(t);
      if (i < 0) return;
      const c = stateRing.cols;
      c[S.x][i] = msg.position_m;
      c[S.v][i] = msg.velocity_mps;
      c[S.fm][i] = msg.measured_force_n;
      c[S.fd][i] = msg.desired_force_n;
      c[S.fc][i] = msg.control_force_n;
      c[S.fh][i] = hold.fh;
      c[S.status][i] = statusIndex(msg.status);
      last.state = {
        stamp_ns: str(msg.stamp_ns), seq: num(msg.seq), stream_id: str(msg.stream_id),
        position_m: msg.position_m, velocity_mps: msg.velocity_mps, acceleration_mps2: msg.acceleration_mps2,
        measured_force_n: msg.measured_force_n, desired_force_n: msg.desired_force_n,
        control_force_n: msg.control_force_n, status: String(msg.status).replace(/^STATUS_/, ""),
        command_seq: num(msg.command_seq), t,
      };
      dirty = true;
    }
    function onCommand(msg) {
      hold.fh = msg.force_n;
      last.command = { stamp_ns: str(msg.stamp_ns), seq: num(msg.seq), stream_id: str(msg.stream_id),
        force_n: msg.force_n, phase: String(msg.phase).replace(/^PHASE_/, "") };
    }
    function onLink(msg, stamp) {
      const ms = msg.one_way_delay_s * 1e3;
      const forward = isForward(msg.direction);
      if (forward) hold.fwdDelay = ms; else hold.bwdDelay = ms;
      const i = linkRing.rowFor(rel(stamp));
      if (i >= 0) {
        const c = linkRing.cols;
        const col = forward ? 1 : 2, other = 3 - col;
        c[col][i] = Number.isNaN(c[col][i]) ? ms : Math.max(c[col][i], ms);
        if (Number.isNaN(c[other][i])) c[other][i] = forward ? hold.bwdDelay : hold.fwdDelay;
        dirty = true;
      }
      const l = last.link || (last.link = { forward_ms: null, backward_ms: null });
      if (forward) l.forward_ms = ms; else l.backward_ms = ms;
    }
    function onNetem(msg, stamp) {
      const forward = isForward(msg.direction);
      const dropped = num(msg.dropped);
      if (forward) hold.fwdDrop = dropped; else hold.bwdDrop = dropped;
      const i = netemRing.rowFor(rel(stamp));
      if (i >= 0) {
        netemRing.cols[1][i] = hold.fwdDrop;
        netemRing.cols[2][i] = hold.bwdDrop;
        dirty = true;
      }
      const n = last.netem || (last.netem = {});
      n[forward ? "forward" : "backward"] = { dropped, forwarded: num(msg.forwarded), spec: msg.spec };
    }
    // Topic -> handler; with one domain /command and /state. Not subscribed:
    // /slave/command and /master/state (the samples after the link: /link has
    // the delays they took), so that a small machine's browser takes 2,000
    // messages a second fewer.
    const HANDLERS = {
      "/slave/state": onState,
      "/state": onState,
      "/master/command": onCommand,
      "/command": onCommand,
      "/link": onLink,
      "/netem/stats": onNetem,
    };
    // /batch carries the same samples 50 times a second, ~80 to a message:
    // a browser pays per WebSocket message (the network process, IPC, an
    // event each), so when the view offers it the page takes it instead of
    // the three 1 kHz channels.
    function onBatch(msg) {
      for (const c of msg.master_commands) onCommand(c);
      for (const st of msg.slave_states) onState(st, BigInt(st.stamp_ns));
      for (const l of msg.link) onLink(l, BigInt(l.stamp_ns));
      samplesInBatches += msg.master_commands.length + msg.slave_states.length + msg.link.length;
    }
    const BATCH_HANDLERS = { "/batch": onBatch, "/netem/stats": onNetem };
    let samplesInBatches = 0;

    // A frame for the page: the window's rows of every ring.
    function snapshot() {
      const newest = Math.max(stateRing.lastTime(), linkRing.lastTime(), netemRing.lastTime());
      const xMax = Number.isFinite(newest) ? Math.max(newest, WINDOW_S) : WINDOW_S;
      const xMin = xMax - WINDOW_S;
      return {
        op: "frame", xMin, xMax,
        state: stateRing.arrays(xMin - 1), link: linkRing.arrays(xMin - 1), netem: netemRing.arrays(xMin - 1),
        last: JSON.parse(JSON.stringify(last)), stats,
      };
    }
    // A frame is pushed at most every FRAME_MS while there is new data: from
    // the message handler (a worker busy with messages may run its timers
    // late) and from a timer (when messages stop). The page draws the newest.
    let lastFrameAt = -Infinity;
    function sendFrame(now) {
      dirty = false;
      lastFrameAt = now;
      self.postMessage(snapshot());
    }
    function maybeSendFrame() {
      if (!dirty) return;
      const now = performance.now();
      if (now - lastFrameAt >= FRAME_MS) sendFrame(now);
    }
    setInterval(maybeSendFrame, FRAME_MS / 3);
    let lastRateAt = Date.now();
    setInterval(() => {
      const now = Date.now(), dt = (now - lastRateAt) / 1000;
      lastRateAt = now;
      let total = 0;
      for (const topic of Object.keys(counts)) {
        stats.rates[topic] = Math.round(counts[topic] / dt);
        total += counts[topic];
        counts[topic] = 0;
      }
      stats.rate = Math.round(total / dt);
      stats.sampleRate = Math.round(samplesInBatches / dt);  // /batch: the samples it carried
      samplesInBatches = 0;
    }, 1000);

    // --- the Foxglove WebSocket connection -----------------------------------
    let ws = null;
    let retryMs = 500;
    let subscriptions = new Map();  // subscription id -> { channelId, topic, handler, registry, type }
    let nextSubscription = 1;
    const schemaCache = new Map();  // schema text -> registry
    let sessionId = null;  // the server's, from serverInfo

    function conn(state, text) {
      self.postMessage({ op: "conn", state, text, stats });
    }
    function resetData() {
      stateRing.clear();
      linkRing.clear();
      netemRing.clear();
      for (const k of Object.keys(hold)) hold[k] = NaN;
      for (const k of Object.keys(last)) last[k] = null;
      t0 = null;
      dirty = true;
    }
    // A row of no values after each ring's newest: the plots show the time
    // the dropped queue held as a gap, not a line across it.
    function markGap() {
      for (const ring of [stateRing, linkRing, netemRing]) {
        if (ring.count) ring.rowFor(ring.lastTime() + BUCKET_S);
      }
      dirty = true;
    }
    function onAdvertise(channels) {
      const subs = [];
      const batched = channels.some((ch) => ch.topic === "/batch" && ch.encoding === "protobuf");
      const handlers = batched ? BATCH_HANDLERS : HANDLERS;
      for (const ch of channels) {
        const handler = handlers[ch.topic];
        if (!handler || ch.encoding !== "protobuf" || ch.schemaEncoding !== "protobuf") continue;
        let already = false;
        for (const s of subscriptions.values()) if (s.channelId === ch.id) already = true;
        if (already) continue;
        let registry = schemaCache.get(ch.schema);
        try {
          if (!registry) {
            registry = PD.parseDescriptorSet(PD.fromBase64(ch.schema));
            schemaCache.set(ch.schema, registry);
          }
          if (!registry.messages.has(ch.schemaName)) throw new Error("no type " + ch.schemaName);
        } catch (e) {
          stats.decodeErrors++;
          continue;
        }
        const id = nextSubscription++;
        subscriptions.set(id, { channelId: ch.id, topic: ch.topic, handler, registry, type: ch.schemaName });
        subs.push({ id, channelId: ch.id });
        counts[ch.topic] = 0;
      }
      if (subs.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      stats.channels = Array.from(subscriptions.values(), (s) => s.topic);
    }
    function onUnadvertise(ids) {
      for (const [sid, s] of Array.from(subscriptions)) if (ids.includes(s.channelId)) subscriptions.delete(sid);
      stats.channels = Array.from(subscriptions.values(), (s) => s.topic);
    }
    function onBinary(buf) {
      const bytes = new Uint8Array(buf);
      if (bytes.length < 13 || bytes[0] !== 0x01) return;  // message data only
      const dv = new DataView(buf);
      const sub = subscriptions.get(dv.getUint32(1, true));
      if (!sub) return;
      const stamp = dv.getBigUint64(5, true);
      stats.messages++;
      counts[sub.topic]++;
      let msg;
      try {
        msg = PD.decode(sub.registry, sub.type, bytes.subarray(13));
      } catch (e) {
        stats.decodeErrors++;
        return;
      }
      sub.handler(msg, stamp);
      maybeSendFrame();
    }
    function connect() {
      const url = (self.location.protocol === "https:" ? "wss://" : "ws://") + self.location.host + "/";
      conn("connecting", "connecting");
      try {
        ws = new WebSocket(url, "foxglove.websocket.v1");
      } catch (e) {
        scheduleReconnect();
        return;
      }
      ws.binaryType = "arraybuffer";
      ws.onopen = () => {
        stats.connected = true;
        stats.connections++;
        retryMs = 500;
        baselineMs = Infinity;
        behindSince = null;
        subscriptions = new Map();
        nextSubscription = 1;
        conn("open", "connected");
      };
      const socket = ws;
      ws.onmessage = (ev) => {
        if (ws !== socket) return;  // closed: what it had queued is dropped
        if (typeof ev.data !== "string") {
          onBinary(ev.data);
          return;
        }
        let m;
        try {
          m = JSON.parse(ev.data);
        } catch (e) {
          return;
        }
        if (m.op === "serverInfo") {
          // A new session (the view restarted): a new window. The same one
          // (a reconnection that dropped a queue): the plots go on.
          if (m.sessionId === undefined || m.sessionId !== sessionId) resetData();
          else markGap();
          sessionId = m.sessionId;
          stats.server = (m.name || "server") + (m.sessionId ? " · session " + m.sessionId : "");
          conn("open", "connected");
        } else if (m.op === "advertise") {
          onAdvertise(m.channels || []);
        } else if (m.op === "unadvertise") {
          onUnadvertise(m.channelIds || []);
        }
      };
      ws.onerror = () => {};  // onclose follows and reconnects
      ws.onclose = () => {
        if (ws !== socket) return;
        stats.connected = false;
        ws = null;
        scheduleReconnect();
      };
    }
    function scheduleReconnect() {
      conn("closed", "reconnecting in " + (retryMs / 1000).toFixed(1) + " s");
      setTimeout(connect, retryMs);
      retryMs = Math.min(Math.max(retryMs * 2, 500), 4000);
    }
    connect();
  }

  // ===========================================================================
  // The page: plots and the status bar.
  function page() {
    const TEXT_MS = 200;        // the status bar's text, 5 times a second
    const PLOT_HEIGHT = 210;
    const $ = (id) => document.getElementById(id);

    const view = {
      frames: 0,        // redraws since the page loaded
      fps: 0,           // redraws over the last second
      drawMs: 0,        // time a redraw takes on the page's thread (moving average)
      messages: 0,      // messages the worker received
      decodeErrors: 0,
      connected: false,
      connections: 0,   // successful connections (reconnects = connections - 1)
      flushes: 0,       // reconnections to drop a queue the page had fallen behind on
      rate: 0,          // messages/s over the last second
      sampleRate: 0,    // samples/s carried by /batch
      rates: {},        // topic -> messages/s
      channels: [],     // topics subscribed
      last: { state: null, command: null, link: null, netem: null },
    };
    window.ffteleopView = view;

    let xMin = 0, xMax = WINDOW_S;
    const COLORS = { x: "#1565c0", fm: "#c62828", fd: "#2e7d32", fc: "#6a1b9a", fh: "#ef6c00",
      fwd: "#00838f", bwd: "#ad1457", status: "#455a64" };
    function plotOptions(title, yLabel, series, extra) {
      const opts = {
        title,
        width: 600,
        height: PLOT_HEIGHT,
        pxAlign: false,
        scales: { x: { time: false, range: () => [xMin, xMax] } },
        series: [{ label: "t [s]", value: (u, v) => (v == null ? "–" : v.toFixed(2)) }].concat(series),
        axes: [{ label: "t [s]", size: 36 }, { label: yLabel, size: 64, values: tickValues }],
        cursor: { drag: { x: false, y: false } },
      };
      return Object.assign(opts, extra || {});
    }
    // Tick labels with as many decimals as the ticks' spacing needs (a small
    // range around a large value stays readable: 0.01502, 0.01504, ...).
    function tickValues(u, splits) {
      const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : 1;
      let decimals = 0;
      while (decimals < 9 && Math.abs(step * 10 ** decimals - Math.round(step * 10 ** decimals)) > 1e-6) decimals++;
      return splits.map((v) => (Math.abs(v) >= 1e5 ? v.toExponential(2) : v.toFixed(decimals)));
    }
    // Solid lines only: dashes cost a software-rendered canvas several times more.
    function line(label, stroke) {
      return { label, stroke, width: 1.25, points: { show: false }, spanGaps: false,
        value: (u, v) => (v == null ? "–" : v.toPrecision(4)) };
    }
    const stepped = window.uPlot && uPlot.paths && uPlot.paths.stepped ? uPlot.paths.stepped({ align: 1 }) : undefined;
    function steps(s) {
      if (stepped) s.paths = stepped;
      return s;
    }
    // source: which of the worker's rings; cols: its columns (after t).
    const plotSpecs = [
      { el: "plot-position", source: "state", cols: [1],
        opts: plotOptions("position x", "x [m]", [line("x [m]", COLORS.x)]) },
      { el: "plot-velocity", source: "state", cols: [2],
        opts: plotOptions("velocity ẋ", "ẋ [m/s]", [line("ẋ [m/s]", COLORS.x)]) },
      { el: "plot-force", source: "state", cols: [3, 4, 5, 6],
        opts: plotOptions("forces", "F [N]", [line("Fm measured [N]", COLORS.fm), line("Fd desired [N]", COLORS.fd),
          line("Fc control [N]", COLORS.fc), line("Fh operator [N]", COLORS.fh)]) },
      { el: "plot-status", source: "state", cols: [7],
        opts: plotOptions("slave status", "status", [steps(Object.assign(line("status", COLORS.status), {
          fill: "rgba(69,90,100,0.15)",
          value: (u, v) => (v == null ? "–" : STATUS_NAMES[v] || String(v)),
        }))], {
          scales: { x: { time: false, range: () => [xMin, xMax] }, y: { range: [-0.3, 2.3] } },
          axes: [{ label: "t [s]", size: 36 }, { size: 90, splits: () => [0, 1, 2],
            values: (u, vals) => vals.map((v) => STATUS_NAMES[v] || "") }],
        }) },
      { el: "plot-delay", source: "link", cols: [1, 2],
        opts: plotOptions("measured one-way delay (/link)", "delay [ms]", [line("master → slave [ms]", COLORS.fwd),
          line("slave → master [ms]", COLORS.bwd)]) },
      { el: "plot-drops", source: "netem", cols: [1, 2],
        opts: plotOptions("netem drops (/netem/stats)", "dropped", [steps(line("master → slave", COLORS.fwd)),
          steps(line("slave → master", COLORS.bwd))]) },
    ];
    for (const p of plotSpecs) {
      const el = $(p.el);
      p.opts.width = Math.max(300, el.clientWidth - 2);
      p.plot = new uPlot(p.opts, [[]].concat(p.cols.map(() => [])), el);
    }
    window.addEventListener("resize", () => {
      for (const p of plotSpecs) p.plot.setSize({ width: Math.max(300, $(p.el).clientWidth - 2), height: PLOT_HEIGHT });
    });

    function applyStats(s) {
      view.messages = s.messages;
      view.decodeErrors = s.decodeErrors;
      view.connected = s.connected;
      view.connections = s.connections;
      view.flushes = s.flushes;
      view.rate = s.rate;
      view.sampleRate = s.sampleRate;
      view.rates = s.rates;
      view.channels = s.channels;
      $("server").textContent = s.server;
    }
    function draw(f) {
      const t0 = performance.now();
      xMin = f.xMin;
      xMax = f.xMax;
      for (const p of plotSpecs) {
        const d = f[p.source];
        p.plot.setData([d[0]].concat(p.cols.map((c) => d[c])));
      }
      view.last = f.last;
      applyStats(f.stats);
      view.frames++;
      // uPlot draws in a microtask queued by setData(): measured after it.
      queueMicrotask(() => {
        const ms = performance.now() - t0;
        view.drawMs = view.drawMs ? 0.9 * view.drawMs + 0.1 * ms : ms;  // moving average
      });
    }

    // --- the status bar ------------------------------------------------------
    let framesAtRate = 0, rateAt = performance.now();
    function fmt(v, digits) {
      return v == null || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
    }
    function updateText(now) {
      if (now - rateAt >= 1000) {
        view.fps = Math.round((1000 * (view.frames - framesAtRate)) / (now - rateAt));
        framesAtRate = view.frames;
        rateAt = now;
        $("rate").textContent =
          view.rate + " msg/s" + (view.sampleRate ? " (" + view.sampleRate + " samples/s)" : "");
        $("fps").textContent = view.fps + " fps";
        $("channels").textContent = view.channels.map((t) => t + " " + (view.rates[t] || 0) + "/s").join(" · ") +
          (view.decodeErrors ? " · decode errors: " + view.decodeErrors : "");
      }
      const s = view.last.state, c = view.last.command, l = view.last.link, n = view.last.netem;
      const badge = $("status-badge");
      const status = s ? s.status : null;
      const cls = "badge badge-" + (status ? status.toLowerCase() : "none");
      if (badge.className !== cls) badge.className = cls;
      if (badge.textContent !== (status || "no state")) badge.textContent = status || "no state";
      const parts = [];
      if (s) {
        parts.push("x <b>" + fmt(s.position_m, 4) + "</b> m", "ẋ <b>" + fmt(s.velocity_mps, 4) + "</b> m/s",
          "Fm <b>" + fmt(s.measured_force_n, 3) + "</b> N", "Fd <b>" + fmt(s.desired_force_n, 3) + "</b> N",
          "Fc <b>" + fmt(s.control_force_n, 3) + "</b> N", "state seq <b>" + s.seq + "</b>");
      }
      if (c) parts.push("Fh <b>" + fmt(c.force_n, 3) + "</b> N (" + c.phase.toLowerCase() + ")");
      if (l) parts.push("delay → <b>" + fmt(l.forward_ms, 1) + "</b> ms", "← <b>" + fmt(l.backward_ms, 1) + "</b> ms");
      if (n) {
        const f = n.forward, b = n.backward;
        parts.push("netem dropped → <b>" + (f ? f.dropped : "–") + "</b> ← <b>" + (b ? b.dropped : "–") + "</b>");
      }
      const html = parts.map((p) => "<span>" + p + "</span>").join("");
      const values = $("values");
      if (values.innerHTML !== html) values.innerHTML = html;
    }
    function setConn(state, text) {
      const el = $("conn");
      if (el.className !== "conn conn-" + state) el.className = "conn conn-" + state;
      el.textContent = text;
    }

    // --- the worker and the animation frames ---------------------------------
    const script = document.currentScript && document.currentScript.src ? document.currentScript.src : "view.js";
    const w = new Worker(script);
    let pending = null, lastText = 0;
    w.onmessage = (ev) => {
      const m = ev.data;
      if (m.op === "frame") {
        pending = m;  // a frame not drawn yet is superseded
      } else if (m.op === "conn") {
        applyStats(m.stats);
        setConn(m.state, m.text);
      }
    };
    function tick(now) {
      if (pending) {
        const f = pending;
        pending = null;
        draw(f);
      }
      if (now - lastText >= TEXT_MS) {
        lastText = now;
        updateText(now);
      }
      requestAnimationFrame(tick);
    }
    requestAnimationFrame(tick);
  }
})();
