// The clients of tests/bench/view_bench.sh, held on ffteleop-view for a while:
// one headless Chromium on the built-in page and one official Foxglove
// WebSocket client subscribed to every advertised channel.
// Usage: node view_bench_clients.mjs URL SECONDS
// Prints "clients ws_messages=N browser_frames=M console_errors=K".
import { createRequire } from "node:module";

const require = createRequire(new URL("../clients/package.json", import.meta.url));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const puppeteer = require("puppeteer-core");

const [url, secondsText] = process.argv.slice(2);
const seconds = Number(secondsText);
if (!url || !(seconds > 0)) {
  console.error("usage: node view_bench_clients.mjs URL SECONDS");
  process.exit(2);
}

const wsUrl = url.replace(/^http/, "ws");
let wsMessages = 0;
const client = new FoxgloveClient({
  ws: new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
client.on("advertise", (channels) => {
  for (const channel of channels) client.subscribe(channel.id);
});
client.on("message", () => {
  wsMessages += 1;
});
client.on("error", (error) => {
  console.error(`websocket client: ${error.message ?? error}`);
  process.exitCode = 1;
});

const browser = await puppeteer.launch({
  executablePath: "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-extensions"],
});
let consoleErrors = 0;
try {
  const page = await browser.newPage();
  page.on("console", (message) => {
    if (message.type() === "error") consoleErrors += 1;
  });
  page.on("pageerror", () => {
    consoleErrors += 1;
  });
  await page.goto(url, { waitUntil: "load" });
  await new Promise((resolve) => setTimeout(resolve, seconds * 1000));
  const frames = await page.evaluate(() => (window.ffteleopView ? window.ffteleopView.frames : -1));
  console.log(
    `clients ws_messages=${wsMessages} browser_frames=${frames} console_errors=${consoleErrors}`,
  );
} finally {
  await browser.close();
  client.close();
}
