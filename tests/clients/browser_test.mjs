// The built-in page in a real browser (headless Chromium through
// puppeteer-core) against a live ffteleop-view (docs/view.md, "Tests").
// Two steps, run by tests/view/browser_test.sh:
//
//   node browser_test.mjs collect URL OUT.json SECONDS [SCREENSHOT.png]
//     opens URL, collects console errors, page errors and failed requests,
//     samples window.ffteleopView (redraw count, last plotted values) for
//     SECONDS, takes two screenshots of the plots 1 s apart; saves one to
//     SCREENSHOT.png when given.
//   node browser_test.mjs check OUT.json DESCRIPTOR_SET SLAVE.rec MASTER.rec
//     no console or page error; >= 20 redraws a second once the page has
//     caught up with the streams; the plotted state < 1 s behind the slave;
//     the two screenshots differ; every sampled last state (and command) is
//     the recorded sample with its seq and stamp, value for value; after the
//     view's restart the page reconnected by itself.
// Chromium: $CHROMIUM or /usr/bin/chromium, headless, --no-sandbox (root), and
// no network but the view's own address.
import { writeFileSync, readFileSync } from "node:fs";
import puppeteer from "puppeteer-core";
import { loadRoot, readRecording, samples, bySeq } from "./recording.mjs";

const [mode, ...args] = process.argv.slice(2);
if (mode === "collect" && (args.length === 3 || args.length === 4)) {
  await collect(args[0], args[1], Number(args[2]), args[3]);
} else if (mode === "check" && args.length === 4) {
  process.exit(check(...args) ? 0 : 1);
} else {
  console.error("usage: browser_test.mjs collect URL OUT.json SECONDS [SCREENSHOT.png]\n" +
    "       browser_test.mjs check OUT.json DESCRIPTOR_SET SLAVE.rec MASTER.rec");
  process.exit(2);
}

function sleep(ms) {
  return new Promise((r) => setTimeout(r, ms));
}

async function collect(url, outPath, seconds, screenshotPath) {
  const origin = new URL(url);
  const out = { url, consoleErrors: [], pageErrors: [], failedRequests: [], blockedRequests: [], samples: [],
    screenshotsDiffer: null, screenshotBytes: [], fps: null, frames: null, loadMs: null };
  const browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run", "--no-default-browser-check",
      "--disable-extensions", "--disable-sync", "--disable-background-networking", "--disable-component-update",
      "--disable-default-apps", "--disable-domain-reliability", "--metrics-recording-only",
      // Nothing but the view's address resolves or connects.
      `--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE ${origin.hostname}`, "--proxy-server=direct://",
      "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
      "--disable-backgrounding-occluded-windows", "--window-size=1280,1000"],
    defaultViewport: { width: 1280, height: 1000 },
  });
  try {
    const page = await browser.newPage();
    page.on("console", (msg) => {
      if (msg.type() === "error" || msg.type() === "assert") out.consoleErrors.push(msg.text());
    });
    page.on("pageerror", (err) => out.pageErrors.push(String(err && err.message ? err.message : err)));
    page.on("requestfailed", (req) => out.failedRequests.push(req.url() + ": " + (req.failure() || {}).errorText));
    await page.setRequestInterception(true);
    page.on("request", (req) => {
      const u = new URL(req.url());
      if (u.origin === origin.origin || u.protocol === "data:") req.continue();
      else { out.blockedRequests.push(req.url()); req.abort(); }
    });
    const t0 = Date.now();
    await page.goto(url, { waitUntil: "load", timeout: 20000 });
    // Plotting, with the master running (a command plotted).
    await page.waitForFunction(() => window.ffteleopView && window.ffteleopView.last.state &&
      window.ffteleopView.last.command && window.ffteleopView.frames > 2, { timeout: 40000, polling: 100 });
    out.loadMs = Date.now() - t0;

    // Each read also gives the page's lag: the host's clock now minus the
    // newest plotted state's stamp (the slave runs on this host, same clock).
    const read = () => page.evaluate(() => JSON.stringify({ now: performance.now(), frames: window.ffteleopView.frames,
      last: window.ffteleopView.last, rate: window.ffteleopView.rate, rates: window.ffteleopView.rates,
      connections: window.ffteleopView.connections, decodeErrors: window.ffteleopView.decodeErrors,
      drawMs: window.ffteleopView.drawMs, messages: window.ffteleopView.messages, flushes: window.ffteleopView.flushes,
      wallNs: String(BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e3)) * 1000n) }));
    const lagMs = (r) => (r.last.state ? Number(BigInt(r.wallNs) - BigInt(r.last.state.stamp_ns)) / 1e6 : Infinity);
    // A page that has just started (Chromium compiling, the first layouts) may
    // fall behind the 1 kHz streams and then read the view's queue faster
    // than real time for a while: the redraw rate is measured once it has
    // caught up (lag < 500 ms; 20 s at most, the lag is reported either way).
    const caughtUpBy = Date.now() + 20000;
    let r0 = JSON.parse(await read());
    while (lagMs(r0) >= 500 && Date.now() < caughtUpBy) {
      await sleep(200);
      r0 = JSON.parse(await read());
    }
    out.caughtUpMs = Date.now() - t0;
    const first = JSON.parse(await read());
    const end = Date.now() + seconds * 1000;
    while (Date.now() < end) {
      out.samples.push(JSON.parse(await read()));
      await sleep(250);
    }
    const last = JSON.parse(await read());
    out.samples.push(last);
    out.frames = last.frames - first.frames;
    out.fps = (1000 * out.frames) / (last.now - first.now);
    const lags = out.samples.map(lagMs).sort((a, b) => a - b);
    out.lagMs = { median: lags[Math.floor(lags.length / 2)], max: lags[lags.length - 1] };
    // Then the plots must move: two screenshots 1 s apart differ.
    const plots = await page.$("#plots");
    const shot1 = await plots.screenshot({ type: "png" });
    await sleep(1000);
    const shot2 = await plots.screenshot({ type: "png" });
    out.screenshotsDiffer = !Buffer.from(shot1).equals(Buffer.from(shot2));
    out.screenshotBytes = [shot1.length, shot2.length];
    if (screenshotPath) {
      // FFTELEOP_SCREENSHOT_DELAY_S: later into the run (the figure of docs/view.md).
      await sleep(1000 * Number(process.env.FFTELEOP_SCREENSHOT_DELAY_S || 0));
      await page.screenshot({ path: screenshotPath, type: "png", fullPage: true });
      console.log("screenshot saved: " + screenshotPath);
    }
    // The view restarted (FFTELEOP_RESTART_MARKER: the file that asks the
    // shell to restart it on the same port): the page must reconnect by
    // itself and plot new states.
    const marker = process.env.FFTELEOP_RESTART_MARKER;
    if (marker) {
      out.errorsBeforeRestart = out.consoleErrors.length;
      const before = JSON.parse(await read());
      writeFileSync(marker, "restart\n");
      const t = Date.now();
      try {
        await page.waitForFunction((c, stamp) => {
          const v = window.ffteleopView;
          return v.connections > c && v.connected && v.last.state && BigInt(v.last.state.stamp_ns) > BigInt(stamp);
        }, { timeout: 40000, polling: 100 }, before.connections, before.last.state.stamp_ns);
        out.reconnect = { ok: true, ms: Date.now() - t };
        const a = JSON.parse(await read());
        await sleep(1000);
        const b = JSON.parse(await read());
        out.reconnect.fps = (1000 * (b.frames - a.frames)) / (b.now - a.now);
        out.reconnect.connections = b.connections;
      } catch (e) {
        out.reconnect = { ok: false, ms: Date.now() - t, error: String(e.message || e) };
      }
    }
    await page.close();
  } finally {
    await browser.close();
  }
  writeFileSync(outPath, JSON.stringify(out));
  const l = out.samples[out.samples.length - 1];
  console.log(`collected ${out.samples.length} samples, ${out.fps.toFixed(1)} redraws/s (a redraw ` +
    `${l.drawMs.toFixed(1)} ms), ${l.rate} messages/s to the page (${JSON.stringify(l.rates)}), page loaded and ` +
    `plotting in ${out.loadMs} ms, caught up (lag < 500 ms) in ${out.caughtUpMs} ms, then the plotted state ` +
    `${out.lagMs.median.toFixed(0)} ms (median, max ${out.lagMs.max.toFixed(0)} ms) behind the slave's clock`);
}

function check(outPath, descPath, slaveRec, masterRec) {
  const got = JSON.parse(readFileSync(outPath, "utf8"));
  const root = loadRoot(descPath);
  const slaveStates = bySeq(samples(readRecording(root, slaveRec), "state_sent"));
  const masterCommands = bySeq(samples(readRecording(root, masterRec), "command_sent"));
  let ok = true;
  const verdict = (pass, what) => {
    console.log((pass ? "ok   " : "FAIL ") + what);
    if (!pass) ok = false;
    return pass;
  };
  const errors = got.reconnect ? got.consoleErrors.slice(0, got.errorsBeforeRestart) : got.consoleErrors;
  verdict(errors.length === 0, `no console errors (${errors.length})` +
    (errors.length ? ": " + errors.slice(0, 3).join(" | ") : ""));
  verdict(got.pageErrors.length === 0, `no page errors (${got.pageErrors.length})` +
    (got.pageErrors.length ? ": " + got.pageErrors.slice(0, 3).join(" | ") : ""));
  verdict(got.failedRequests.length === 0 && got.blockedRequests.length === 0,
    `every request the page made was to the view and succeeded (failed: ${got.failedRequests.join(", ") || "none"}; ` +
    `elsewhere: ${got.blockedRequests.join(", ") || "none"})`);
  verdict(got.screenshotsDiffer === true, `two screenshots of the plots 1 s apart differ (${got.screenshotBytes.join(" and ")} bytes)`);
  verdict(got.fps >= 20, `${got.fps.toFixed(1)} redraws per second (>= 20)`);
  verdict(got.lagMs.median < 1000, `the plotted state is live: ${got.lagMs.median.toFixed(0)} ms behind the slave's ` +
    `clock (median over the samples, < 1000 ms; max ${got.lagMs.max.toFixed(0)} ms)`);
  if (got.reconnect) {
    verdict(got.reconnect.ok, `the view restarted on its port: the page reconnected and plotted new states in ` +
      `${(got.reconnect.ms / 1000).toFixed(1)} s` + (got.reconnect.ok ? `, then ${got.reconnect.fps.toFixed(1)} ` +
      `redraws/s` : ": " + got.reconnect.error));
    const during = got.consoleErrors.slice(got.errorsBeforeRestart);
    verdict(during.every((e) => /WebSocket connection to .* failed/.test(e)), "while the view restarted: no console " +
      `error but the browser's own refused connections (${during.length})`);
  }
  const s = got.samples;
  verdict(s.every((x) => x.decodeErrors === 0), "the page decoded every message");
  verdict(s.every((x) => x.connections === s[0].connections), `one connection while sampling, never lost (` +
    `${s[0].connections - 1} reconnections before, to drop a queue the starting page had fallen behind on: ` +
    `${s[0].flushes})`);

  const STATE_FIELDS = { position_m: "position_m", velocity_mps: "velocity_mps", acceleration_mps2: "acceleration_mps2",
    measured_force_n: "measured_force_n", desired_force_n: "desired_force_n", control_force_n: "control_force_n" };
  let matched = 0, differ = 0, missing = 0, firstBad = null, seqs = new Set();
  for (const x of s) {
    const st = x.last.state;
    if (!st) { missing++; continue; }
    seqs.add(st.seq);
    const rec = slaveStates.get(st.stream_id + "/" + st.seq);
    if (!rec) { missing++; firstBad = firstBad || { page: st, recorded: null }; continue; }
    let same = rec.stamp_ns === st.stamp_ns && rec.status.replace(/^STATUS_/, "") === st.status &&
      String(rec.command_seq) === String(st.command_seq);
    for (const [pageKey, recKey] of Object.entries(STATE_FIELDS)) same = same && rec[recKey] === st[pageKey];
    if (same) matched++;
    else { differ++; firstBad = firstBad || { page: st, recorded: rec }; }
  }
  verdict(missing === 0 && differ === 0 && matched > 0, `the page's last plotted state is the slave's recorded ` +
    `sample at that stamp, value for value: ${matched} of ${s.length} samples (${differ} differ, ${missing} not found)`) ||
    console.log(JSON.stringify(firstBad));
  verdict(seqs.size >= s.length / 2, `the last state moves on (${seqs.size} distinct seqs in ${s.length} samples)`);
  let cmdOk = 0, cmdBad = 0;
  for (const x of s) {
    const c = x.last.command;
    if (!c) continue;
    const rec = masterCommands.get(c.stream_id + "/" + c.seq);
    if (rec && rec.stamp_ns === c.stamp_ns && rec.force_n === c.force_n) cmdOk++;
    else cmdBad++;
  }
  verdict(cmdOk > 0 && cmdBad === 0, `the last operator force Fh is the master's recorded command (${cmdOk} match, ${cmdBad} not)`);
  console.log(ok ? "browser_test: all checks passed" : "browser_test: FAILED");
  return ok;
}
