// The built-in page of ffteleop-view (docs/view.md, "Web page").
//
// Connects to the Foxglove WebSocket endpoint of the port that served it
// (subprotocol foxglove.websocket.v1), subscribes to the command, state, link
// and netem channels it knows, decodes their protobuf payloads with
// protobuf_decode.js from the advertised FileDescriptorSets, and plots the
// last WINDOW_S seconds with uPlot. The 1 kHz streams are decimated into
// fixed-size ring buffers (one row per BUCKET_S of sample time, holding the
// newest sample of the bucket), so memory stays bounded however long it runs.
// Redraws at most every FRAME_MS on requestAnimationFrame, when data arrived.
//
// For tests: window.ffteleopView = { frames, last: { state, command, ... } },
// `last` being the values of the newest plotted rows (stamps as strings).
(function () {
  "use strict";

  const WINDOW_S = 10;        // the plots' time window
  const BUCKET_S = 0.02;      // one ring row per 20 ms of sample time (500 per window)
  const RING_ROWS = 1000;     // 20 s of rows: the window and a margin
  const FRAME_MS = 30;        // redraw about 33 times a second (at most once a frame)
  const FRAME_SLACK_MS = 6;   // a frame early enough counts as on time
  const TEXT_MS = 200;        // the text of the status bar, 5 times a second
  const PLOT_HEIGHT = 210;
  const STATUS_NAMES = ["ACTIVE", "SAFE_HOLD", "FAULT"];

  const PD = window.ProtobufDecode;
  const $ = (id) => document.getElementById(id);

  const view = {
    frames: 0,        // redraws since the page loaded
    messages: 0,      // messages received since the page loaded
    decodeErrors: 0,
    connected: false,
    connections: 0,   // successful connections (reconnects = connections - 1)
    rates: {},        // topic -> messages/s over the last second
    channels: [],     // topics subscribed
    last: { state: null, command: null, masterState: null, link: null, netem: null },
  };
  window.ffteleopView = view;

  // --- ring buffers ----------------------------------------------------------
  // Columns: 0 is the time (seconds since the connection's first sample), the
  // others values; NaN is "no value" (a gap in the plot).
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
    // bucket, else a new row (the oldest dropped when full); -1 for a sample
    // older than the newest row's bucket.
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
    // Plain arrays (uPlot's data) of the rows with time >= tMin.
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

  // state ring: t, x (slave), x at the master, v (slave), v at the master, Fm, Fd, Fc, Fh, status
  const S = { x: 1, xm: 2, v: 3, vm: 4, fm: 5, fd: 6, fc: 7, fh: 8, status: 9 };
  const stateRing = new Ring(10, RING_ROWS);
  // link ring: t, forward delay [ms], backward delay [ms] (the bucket's largest)
  const linkRing = new Ring(3, RING_ROWS);
  // netem ring: t, forward dropped, backward dropped (cumulative)
  const netemRing = new Ring(3, 600);

  // Values held between the rows of the stream that drives a ring.
  const hold = { xm: NaN, vm: NaN, fh: NaN, fwdDelay: NaN, bwdDelay: NaN, fwdDrop: NaN, bwdDrop: NaN };
  let t0 = null;       // BigInt stamp of the connection's first sample
  let dirty = false;   // data since the last redraw

  function rel(stampNs) {
    if (t0 === null) t0 = stampNs;
    return Number(stampNs - t0) / 1e9;
  }
  function big(v) {
    return typeof v === "bigint" ? v : BigInt(Math.trunc(Number(v)));
  }
  function num(v) {
    return typeof v === "bigint" ? Number(v) : v;
  }
  function statusIndex(s) {
    if (typeof s === "number") return s;
    const i = STATUS_NAMES.indexOf(String(s).replace(/^STATUS_/, ""));
    return i < 0 ? NaN : i;
  }

  // --- channel handlers, by topic --------------------------------------------
  function onState(msg, stamp) {
    const t = rel(stamp);
    const i = stateRing.rowFor(t);
    const c = stateRing.cols;
    if (i >= 0) {
      c[S.x][i] = msg.position_m;
      c[S.v][i] = msg.velocity_mps;
      c[S.fm][i] = msg.measured_force_n;
      c[S.fd][i] = msg.desired_force_n;
      c[S.fc][i] = msg.control_force_n;
      c[S.status][i] = statusIndex(msg.status);
      c[S.xm][i] = hold.xm;
      c[S.vm][i] = hold.vm;
      c[S.fh][i] = hold.fh;
      pendingLast.state = {
        stamp_ns: big(msg.stamp_ns).toString(), seq: num(msg.seq), stream_id: big(msg.stream_id).toString(),
        position_m: msg.position_m, velocity_mps: msg.velocity_mps, acceleration_mps2: msg.acceleration_mps2,
        measured_force_n: msg.measured_force_n, desired_force_n: msg.desired_force_n,
        control_force_n: msg.control_force_n, status: String(msg.status).replace(/^STATUS_/, ""),
        command_seq: num(msg.command_seq), t,
      };
      if (pendingLast.command) pendingLast.state.command_force_n = pendingLast.command.force_n;
      dirty = true;
    }
  }
  function onMasterState(msg) {
    hold.xm = msg.position_m;
    hold.vm = msg.velocity_mps;
    pendingLast.masterState = { stamp_ns: big(msg.stamp_ns).toString(), seq: num(msg.seq),
      position_m: msg.position_m, velocity_mps: msg.velocity_mps };
  }
  function onCommand(msg) {
    hold.fh = msg.force_n;
    pendingLast.command = { stamp_ns: big(msg.stamp_ns).toString(), seq: num(msg.seq),
      stream_id: big(msg.stream_id).toString(), force_n: msg.force_n,
      phase: String(msg.phase).replace(/^PHASE_/, "") };
  }
  function onLink(msg, stamp) {
    const ms = msg.one_way_delay_s * 1e3;
    const forward = msg.direction === "LINK_FORWARD" || msg.direction === 1;
    const t = rel(stamp);
    const i = linkRing.rowFor(t);
    if (forward) hold.fwdDelay = ms; else hold.bwdDelay = ms;
    if (i >= 0) {
      const c = linkRing.cols;
      const col = forward ? 1 : 2;
      const fresh = Number.isNaN(c[col][i]);
      c[col][i] = fresh ? ms : Math.max(c[col][i], ms);
      if (Number.isNaN(c[3 - col][i])) c[3 - col][i] = forward ? hold.bwdDelay : hold.fwdDelay;
      dirty = true;
    }
    const l = pendingLast.link || (pendingLast.link = { forward_ms: null, backward_ms: null });
    if (forward) l.forward_ms = ms; else l.backward_ms = ms;
  }
  function onNetem(msg, stamp) {
    const forward = msg.direction === "LINK_FORWARD" || msg.direction === 1;
    const dropped = num(msg.dropped);
    if (forward) hold.fwdDrop = dropped; else hold.bwdDrop = dropped;
    const t = rel(stamp);
    const i = netemRing.rowFor(t);
    if (i >= 0) {
      netemRing.cols[1][i] = hold.fwdDrop;
      netemRing.cols[2][i] = hold.bwdDrop;
      dirty = true;
    }
    const n = pendingLast.netem || (pendingLast.netem = {});
    n[forward ? "forward" : "backward"] = { dropped, forwarded: num(msg.forwarded), spec: msg.spec,
      added_delay_p50_ms: msg.added_delay_p50_ms };
  }
  // Topic -> [last-values key, handler]. With one domain /command and /state.
  const HANDLERS = {
    "/slave/state": onState,
    "/state": onState,
    "/master/state": onMasterState,
    "/master/command": onCommand,
    "/command": onCommand,
    // /slave/command is not subscribed: the plots have the operator force as
    // sent, and /link the delay it took (a browser on a small machine draws
    // faster for the 1,000 messages a second it does not take).
    "/link": onLink,
    "/netem/stats": onNetem,
  };
  const pendingLast = { state: null, command: null, masterState: null, link: null, netem: null };

  // --- plots -----------------------------------------------------------------
  let xMin = 0, xMax = WINDOW_S;
  const COLORS = { slave: "#1565c0", master: "#90a4ae", fm: "#c62828", fd: "#2e7d32", fc: "#6a1b9a",
    fh: "#ef6c00", fwd: "#00838f", bwd: "#ad1457", status: "#455a64" };

  function plotOptions(title, yLabel, series, extra) {
    const opts = {
      title,
      width: 600,
      height: PLOT_HEIGHT,
      pxAlign: false,
      scales: { x: { time: false, range: () => [xMin, xMax] } },
      series: [{ label: "t [s]", value: (u, v) => (v == null ? "–" : v.toFixed(2)) }].concat(series),
      axes: [{ label: "t [s]", size: 36 }, { label: yLabel, size: 60 }],
      legend: { show: true },
      cursor: { drag: { x: false, y: false } },
    };
    return Object.assign(opts, extra || {});
  }
  // Solid lines only: dashes cost a software-rendered canvas several times more.
  function line(label, stroke, width) {
    return { label, stroke, width: width || 1.25, points: { show: false }, spanGaps: false,
      value: (u, v) => (v == null ? "–" : v.toPrecision(4)) };
  }

  const plotSpecs = [
    // The state as the master has it (after the link) under the slave's own.
    { el: "plot-position", ring: stateRing, cols: [S.xm, S.x],
      opts: plotOptions("position x", "x [m]", [line("x at master [m]", COLORS.master, 2.5), line("x slave [m]", COLORS.slave)]) },
    { el: "plot-velocity", ring: stateRing, cols: [S.vm, S.v],
      opts: plotOptions("velocity ẋ", "ẋ [m/s]", [line("ẋ at master [m/s]", COLORS.master, 2.5), line("ẋ slave [m/s]", COLORS.slave)]) },
    { el: "plot-force", ring: stateRing, cols: [S.fm, S.fd, S.fc, S.fh],
      opts: plotOptions("forces", "F [N]", [line("Fm measured [N]", COLORS.fm), line("Fd desired [N]", COLORS.fd),
        line("Fc control [N]", COLORS.fc), line("Fh operator [N]", COLORS.fh)]) },
    { el: "plot-status", ring: stateRing, cols: [S.status],
      opts: plotOptions("slave status", "status", [Object.assign(line("status", COLORS.status), {
        fill: "rgba(69,90,100,0.15)",
        value: (u, v) => (v == null ? "–" : STATUS_NAMES[v] || String(v)),
      })], {
        scales: { x: { time: false, range: () => [xMin, xMax] }, y: { range: [-0.3, 2.3] } },
        axes: [{ label: "t [s]", size: 36 }, { size: 90, splits: () => [0, 1, 2],
          values: (u, vals) => vals.map((v) => STATUS_NAMES[v] || "") }],
      }) },
    { el: "plot-delay", ring: linkRing, cols: [1, 2],
      opts: plotOptions("measured one-way delay (/link)", "delay [ms]", [line("master → slave [ms]", COLORS.fwd),
        line("slave → master [ms]", COLORS.bwd)]) },
    { el: "plot-drops", ring: netemRing, cols: [1, 2],
      opts: plotOptions("netem drops (/netem/stats)", "dropped", [line("master → slave", COLORS.fwd),
        line("slave → master", COLORS.bwd)]) },
  ];
  const steppedOK = window.uPlot && uPlot.paths && uPlot.paths.stepped;
  if (steppedOK) {
    plotSpecs[3].opts.series[1].paths = uPlot.paths.stepped({ align: 1 });
    plotSpecs[5].opts.series[1].paths = uPlot.paths.stepped({ align: 1 });
    plotSpecs[5].opts.series[2].paths = uPlot.paths.stepped({ align: 1 });
  }
  for (const p of plotSpecs) {
    const el = $(p.el);
    p.opts.width = Math.max(300, el.clientWidth - 2);
    p.plot = new uPlot(p.opts, [[]].concat(p.cols.map(() => [])), el);
  }
  function resize() {
    for (const p of plotSpecs) p.plot.setSize({ width: Math.max(300, $(p.el).clientWidth - 2), height: PLOT_HEIGHT });
  }
  window.addEventListener("resize", resize);

  function redraw() {
    const newest = Math.max(stateRing.lastTime(), linkRing.lastTime(), netemRing.lastTime());
    xMax = Number.isFinite(newest) ? Math.max(newest, WINDOW_S) : WINDOW_S;
    xMin = xMax - WINDOW_S;
    const cache = new Map();
    for (const p of plotSpecs) {
      let all = cache.get(p.ring);
      if (!all) {
        all = p.ring.arrays(xMin - 1);
        cache.set(p.ring, all);
      }
      p.plot.setData([all[0]].concat(p.cols.map((c) => all[c])));
    }
    for (const k of Object.keys(pendingLast)) view.last[k] = pendingLast[k] && Object.assign({}, pendingLast[k]);
    view.frames++;
  }

  // --- the status bar --------------------------------------------------------
  let framesAtLastText = 0, lastRateAt = performance.now();
  const counts = {};
  function fmt(v, digits) {
    return v == null || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
  }
  function updateText(now) {
    if (now - lastRateAt >= 1000) {
      const dt = (now - lastRateAt) / 1000;
      let total = 0;
      for (const topic of Object.keys(counts)) {
        view.rates[topic] = Math.round(counts[topic] / dt);
        total += counts[topic];
        counts[topic] = 0;
      }
      view.rate = Math.round(total / dt);
      view.fps = Math.round((view.frames - framesAtLastText) / dt);
      framesAtLastText = view.frames;
      lastRateAt = now;
      $("rate").textContent = view.rate + " msg/s";
      $("fps").textContent = view.fps + " fps";
      $("channels").textContent = view.channels.map((t) => t + " " + (view.rates[t] || 0) + "/s").join(" · ") +
        (view.decodeErrors ? " · decode errors: " + view.decodeErrors : "");
    }
    const s = view.last.state, c = view.last.command, l = view.last.link, n = view.last.netem;
    const badge = $("status-badge");
    const status = s ? s.status : null;
    const cls = "badge badge-" + (status ? status.toLowerCase() : "none");
    if (badge.className !== cls) badge.className = cls;
    badge.textContent = status || "no state";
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

  let lastDraw = 0, lastText = 0;
  function tick(now) {
    if (dirty && now - lastDraw >= FRAME_MS - FRAME_SLACK_MS) {
      dirty = false;
      lastDraw = now;
      redraw();
    }
    if (now - lastText >= TEXT_MS) {
      lastText = now;
      updateText(now);
    }
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);

  // --- the Foxglove WebSocket connection -------------------------------------
  let ws = null;
  let retryMs = 500;
  let subscriptions = new Map();  // subscription id -> { topic, handler, decode }
  const schemaCache = new Map();  // schema text -> registry

  function setConn(state, text) {
    const el = $("conn");
    el.className = "conn conn-" + state;
    el.textContent = text;
  }
  function resetData() {
    stateRing.clear();
    linkRing.clear();
    netemRing.clear();
    for (const k of Object.keys(hold)) hold[k] = NaN;
    for (const k of Object.keys(pendingLast)) pendingLast[k] = null;
    t0 = null;
    dirty = true;
  }

  function onAdvertise(channels) {
    const subs = [];
    for (const ch of channels) {
      const handler = HANDLERS[ch.topic];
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
        view.decodeErrors++;
        continue;
      }
      const id = nextSubscription++;
      subscriptions.set(id, { channelId: ch.id, topic: ch.topic, handler, registry, type: ch.schemaName });
      subs.push({ id, channelId: ch.id });
      counts[ch.topic] = 0;
    }
    if (subs.length) {
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      view.channels = Array.from(subscriptions.values(), (s) => s.topic);
    }
  }
  function onUnadvertise(ids) {
    const gone = [];
    for (const [sid, s] of subscriptions) if (ids.includes(s.channelId)) gone.push(sid);
    for (const sid of gone) subscriptions.delete(sid);
    view.channels = Array.from(subscriptions.values(), (s) => s.topic);
  }
  let nextSubscription = 1;

  function onBinary(buf) {
    const bytes = new Uint8Array(buf);
    if (bytes.length < 13 || bytes[0] !== 0x01) return;  // only message data
    const dv = new DataView(buf);
    const sub = subscriptions.get(dv.getUint32(1, true));
    if (!sub) return;
    const stamp = dv.getBigUint64(5, true);
    view.messages++;
    counts[sub.topic] = (counts[sub.topic] || 0) + 1;
    let msg;
    try {
      msg = PD.decode(sub.registry, sub.type, bytes.subarray(13));
    } catch (e) {
      view.decodeErrors++;
      return;
    }
    sub.handler(msg, stamp);
  }

  function connect() {
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/";
    setConn("connecting", "connecting");
    try {
      ws = new WebSocket(url, "foxglove.websocket.v1");
    } catch (e) {
      scheduleReconnect();
      return;
    }
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      view.connected = true;
      view.connections++;
      retryMs = 500;
      subscriptions = new Map();
      nextSubscription = 1;
      resetData();
      setConn("open", "connected");
    };
    ws.onmessage = (ev) => {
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
        $("server").textContent = (m.name || "server") + (m.sessionId ? " · session " + m.sessionId : "");
      } else if (m.op === "advertise") {
        onAdvertise(m.channels || []);
      } else if (m.op === "unadvertise") {
        onUnadvertise(m.channelIds || []);
      } else if (m.op === "status") {
        $("server").title = m.message || "";
      }
    };
    ws.onerror = () => {};  // onclose follows and reconnects
    ws.onclose = () => {
      const was = view.connected;
      view.connected = false;
      ws = null;
      if (was) setConn("closed", "disconnected");
      scheduleReconnect();
    };
  }
  function scheduleReconnect() {
    setConn("closed", "reconnecting in " + (retryMs / 1000).toFixed(1) + " s");
    setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, 4000);
  }
  connect();
})();
