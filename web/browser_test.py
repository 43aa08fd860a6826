#!/usr/bin/env python3
"""The web build in a real headless Chromium, driven over the DevTools protocol (CDP).

    python3 web/browser_test.py SITE_DIR --out SHOTS_DIR [--dpna NATIVE_DPNA] [--bench]

Serves SITE_DIR (what `bash web/build.sh` wrote) on 127.0.0.1 and runs the checks twice, with
WebGPU and with `?backend=gl` (WebGL2), each in a fresh browser profile:

- the page loads without console errors and reports the expected backend;
- the canvas is not blank (hundreds of colours in the browser's screenshot);
- ArrowRight steps: the tab title's m advances and the picture changes, and the page opened
  again without a link comes back at that displacement (the browser's storage);
- a share link of a world that is not built in (made here, independently of the app's
  code: raw DEFLATE + base64url) opens that world at its displacement (title and picture);
- File > Export view as PNG (both backends) and run as GIF (WebGPU) render on the page's
  device and arrive as downloads;
- a broken link shows the app's message and the built-in S1;
- with --dpna: `?selfcheck` plans every built-in world in the page, and M and the waypoints
  must equal the native `dpna plan --json` (to 1e-4 of the world's size).

Screenshots go to SHOTS_DIR. With --bench it also measures, per backend, the time from
navigation to the first drawn world and the app's own `?frame_stats=120` (1280x720, every
layer, one displacement per frame), and prints them. Browser and server are stopped by their
PIDs. Needs Debian's chromium, python3-websocket and python3-pil.
"""

import argparse
import base64
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import tomllib
import urllib.request
import zlib

import websocket
from PIL import Image

WIDTH, HEIGHT = 1280, 720
# From ../shared/web/SPIKE.md: SwiftShader for WebGL2 (ANGLE) and WebGPU (Vulkan). Never
# --disable-vulkan-surface (it blanks WebGPU screenshots).
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--enable-unsafe-webgpu",
    "--ignore-gpu-blocklist",
    "--enable-features=Vulkan",
    "--use-vulkan=swiftshader",
    f"--window-size={WIDTH},{HEIGHT}",
]

LINK_WORLD = """
name = "Link test: two pillars"
description = "made by web/browser_test.py, not built in"
units = "cm"
bounds = { min = [0.0, 0.0], max = [50.0, 30.0] }
start = { position = [5.0, 15.0], heading_deg = 0.0 }
goal = [45.0, 15.0]

[[obstacles]]
circle = { center = [20.0, 17.0], radius = 4.0 }

[[obstacles]]
rect = { min = [30.0, 4.0], max = [34.0, 14.0] }
"""


class Failure(Exception):
    """A check failed."""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def link_fragment(toml_text, m=None):
    """The share link fragment, written independently of the app: raw DEFLATE, base64url."""
    packer = zlib.compressobj(9, zlib.DEFLATED, -15)
    packed = packer.compress(toml_text.encode()) + packer.flush()
    frag = "world=" + base64.urlsafe_b64encode(packed).decode().rstrip("=")
    return frag + (f"&m={m}" if m is not None else "")


def colours(png):
    img = Image.open(io.BytesIO(png)).convert("RGB")
    return len(img.getcolors(maxcolors=1 << 24) or [])


def differs(a, b):
    ia = Image.open(io.BytesIO(a)).convert("RGB")
    ib = Image.open(io.BytesIO(b)).convert("RGB")
    if ia.size != ib.size:
        return ia.size[0] * ia.size[1]
    diff = sum(1 for pa, pb in zip(ia.getdata(), ib.getdata()) if pa != pb)
    return diff


class Browser:
    """One headless Chromium with its own profile, and a CDP session on its page."""

    def __init__(self, chromium):
        self.profile = tempfile.mkdtemp(prefix="dpna-chromium-")
        self.proc = subprocess.Popen(
            [chromium, *FLAGS, f"--user-data-dir={self.profile}",
             "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.time() + 30
        while not os.path.exists(port_file) or not open(port_file).read().strip():
            if time.time() > deadline or self.proc.poll() is not None:
                raise Failure("chromium did not start (no DevToolsActivePort)")
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        ws_url = None
        while ws_url is None:
            if time.time() > deadline:
                raise Failure("chromium has no page target")
            try:
                targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
                ws_url = next((t["webSocketDebuggerUrl"] for t in targets if t["type"] == "page"), None)
            except OSError:
                pass
            time.sleep(0.1)
        self.ws = websocket.create_connection(ws_url, suppress_origin=True, timeout=120)
        self.next_id = 0
        self.errors = []
        self.call("Runtime.enable")
        self.call("Page.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT,
                  deviceScaleFactor=1, mobile=False)
        self.downloads = os.path.join(self.profile, "downloads")
        os.makedirs(self.downloads)
        self.call("Browser.setDownloadBehavior", behavior="allow", downloadPath=self.downloads)

    def _event(self, msg):
        method = msg.get("method")
        params = msg.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") == "error":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", []))
            self.errors.append(f"console.error: {text}")
        elif method == "Runtime.exceptionThrown":
            d = params.get("exceptionDetails", {})
            self.errors.append(f"exception: {d.get('exception', {}).get('description', d.get('text'))}")

    def call(self, method, **params):
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise Failure(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self._event(msg)

    def eval(self, expr):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True)
        return r.get("result", {}).get("value")

    def status(self, name):
        return self.eval(f"document.getElementById('status')?.getAttribute('data-{name}')")

    def title(self):
        return self.eval("document.title")

    def wait(self, what, cond, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            value = cond()
            if value:
                return value
            err = self.status("init-error")
            if err:
                raise Failure(f"the app did not start: {err}")
            time.sleep(0.1)
        raise Failure(f"timed out waiting for {what} (title {self.title()!r})")

    def navigate(self, url):
        self.call("Page.navigate", url=url)

    def screenshot(self):
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def key(self, key, code, vk, modifiers=0):
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, code=code,
                      windowsVirtualKeyCode=vk, nativeVirtualKeyCode=vk, modifiers=modifiers)

    def download(self, what, name, timeout=60):
        """The bytes of the download `name`, once the browser has written all of it."""
        path = os.path.join(self.downloads, name)
        self.wait(what, lambda: os.path.exists(path) and not os.path.exists(path + ".crdownload"),
                  timeout)
        return open(path, "rb").read()

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


def title_m(title):
    """(world name, m, M) of `dpna: <world name>, m = <i> / <M>`."""
    if not title or not title.startswith("dpna: ") or ", m = " not in title:
        return None
    name, rest = title[len("dpna: "):].rsplit(", m = ", 1)
    i, total = rest.split(" / ")
    return name, int(i), int(total)


def settled(b):
    """Gives the frame that set the title time to reach the screen (the app repaints only
    when something changes, so there is no frame counter to wait on)."""
    time.sleep(1.0)


def check_backend(b, base, query, expect_backend, shots, label):
    sep = "&" if "?" in query else "?"
    t0 = time.time()
    b.navigate(base + query)
    parsed = b.wait("the first world", lambda: title_m(b.title()))
    first_s = time.time() - t0
    backend = b.status("backend")
    if backend != expect_backend:
        raise Failure(f"{label}: backend {backend!r}, expected {expect_backend!r}")
    name, m, total = parsed
    if name != "S1" or m != 0 or total < 2:
        raise Failure(f"{label}: opened {parsed}, expected S1 at m = 0")
    b.wait("the replan", lambda: b.status("replanning") == "false")
    settled(b)
    first = b.screenshot()
    open(os.path.join(shots, f"{label}-s1.png"), "wb").write(first)
    n = colours(first)
    if n < 200:
        raise Failure(f"{label}: the page has {n} colours: blank?")
    print(f"  {label}: S1 drawn ({n} colours, backend {backend}, "
          f"{b.status('first-world-ms')} ms from navigation to the first world)")

    b.eval("document.getElementById('the_canvas_id').focus()")
    b.key("ArrowRight", "ArrowRight", 39)
    stepped = b.wait("ArrowRight to step", lambda: (t := title_m(b.title())) and t[1] == 1 and t)
    settled(b)
    after = b.screenshot()
    open(os.path.join(shots, f"{label}-s1-m1.png"), "wb").write(after)
    changed = differs(first, after)
    if changed < 100:
        raise Failure(f"{label}: ArrowRight changed {changed} pixels")
    print(f"  {label}: ArrowRight -> {stepped}, {changed} pixels changed")

    # The world and the displacement persist in the browser's storage (saved every 3 s):
    # the page opened again without a link comes back at m = 1.
    time.sleep(3.5)
    b.navigate(base + query + sep + "t=again")
    again = b.wait("the persisted displacement",
                   lambda: (t := title_m(b.title())) and t[0] == "S1" and t[1] == 1 and t)
    print(f"  {label}: opened again without a link -> {again}")

    b.navigate(base + query + sep + "t=link#" + link_fragment(LINK_WORLD, 2))
    linked = b.wait("the linked world",
                    lambda: (t := title_m(b.title())) and t[0] == "Link test: two pillars" and t)
    b.wait("the replan", lambda: b.status("replanning") == "false")
    linked = b.wait("m = 2", lambda: (t := title_m(b.title())) and t[1] == 2 and t)
    settled(b)
    shot = b.screenshot()
    open(os.path.join(shots, f"{label}-link.png"), "wb").write(shot)
    if differs(after, shot) < 1000:
        raise Failure(f"{label}: the linked world looks like S1")
    print(f"  {label}: link opened {linked}")

    check_exports(b, shots, label, gif=label == "webgpu")

    broken = link_fragment(LINK_WORLD)[:40]
    b.navigate(base + query + sep + "t=broken#" + broken)
    notice = b.wait("the broken link's message", lambda: b.status("notice"))
    back = b.wait("S1 after the broken link", lambda: (t := title_m(b.title())) and t[0] == "S1" and t)
    settled(b)
    open(os.path.join(shots, f"{label}-broken-link.png"), "wb").write(b.screenshot())
    if "could not be opened" not in notice:
        raise Failure(f"{label}: broken link message {notice!r}")
    print(f"  {label}: broken link -> {back}: {notice.splitlines()[0]}")
    return first_s


CTRL, SHIFT = 2, 8
# The link world's downloads are named after it, as the app names them.
LINK_STEM = "Link_test__two_pillars"


def export_done(b, name):
    """The status bar's message once the export of `name` has ended (an error fails)."""
    def ended():
        message = b.status("message") or ""
        if b.status("exporting") != "false" or name not in message:
            return None
        if not message.startswith("downloaded"):
            raise Failure(f"export of {name}: {message}")
        return message
    return ended


def check_exports(b, shots, label, gif):
    """File > Export view as PNG (Ctrl+E) and, with `gif`, run as GIF (Ctrl+Shift+E): the
    page's own renderer makes them and the browser downloads them."""
    name = LINK_STEM + ".png"
    b.eval("document.getElementById('the_canvas_id').focus()")
    b.key("e", "KeyE", 69, CTRL)
    message = b.wait("the PNG export", export_done(b, name))
    png = b.download("the PNG download", name)
    open(os.path.join(shots, f"{label}-export.png"), "wb").write(png)
    img = Image.open(io.BytesIO(png))
    # The view: the window less the menu, status, timeline and side panels.
    if not (WIDTH // 3 < img.width < WIDTH and HEIGHT // 3 < img.height < HEIGHT):
        raise Failure(f"{label}: exported PNG is {img.size}, not the view's size")
    n = colours(png)
    if n < 100:
        raise Failure(f"{label}: the exported PNG has {n} colours: blank?")
    print(f"  {label}: {message}: {img.size[0]}x{img.size[1]}, {n} colours")
    if not gif:
        return
    name = LINK_STEM + ".gif"
    b.key("E", "KeyE", 69, CTRL | SHIFT)
    t0 = time.time()
    message = b.wait("the GIF export", export_done(b, name), timeout=300)
    data = b.download("the GIF download", name)
    anim = Image.open(io.BytesIO(data))
    if data[:6] != b"GIF89a" or anim.size != (960, 540) or anim.n_frames < 20:
        raise Failure(f"{label}: exported GIF {data[:6]!r} {anim.size}, {anim.n_frames} frames")
    first = anim.convert("RGB")
    anim.seek(anim.n_frames - 1)
    last = anim.convert("RGB")
    if first.tobytes() == last.tobytes():
        raise Failure(f"{label}: the exported GIF does not move")
    print(f"  {label}: {message}: {anim.n_frames} frames in {time.time() - t0:.0f} s")


def selfcheck(b, base, dpna, root):
    b.navigate(base + "?selfcheck")
    raw = b.wait("the self-check", lambda: b.status("selfcheck"), timeout=300)
    web = json.loads(raw)
    for stem in sorted(web):
        path = os.path.join(root, "worlds", f"{stem}.toml")
        native = json.loads(subprocess.run([dpna, "plan", "--json", "--no-trajectory", path],
                                           check=True, capture_output=True, text=True).stdout)
        w = web[stem]
        if "error" in w:
            raise Failure(f"selfcheck {stem}: {w['error']}")
        bounds = tomllib.load(open(path, "rb")).get("bounds", {})
        lo, hi = bounds.get("min", [0, 0]), bounds.get("max", [1, 1])
        size = max(hi[0] - lo[0], hi[1] - lo[1])
        if w["displacements"] != native["displacements"] or w["status"] != native["status"]:
            raise Failure(f"selfcheck {stem}: browser M = {w['displacements']} ({w['status']}), "
                          f"native M = {native['displacements']} ({native['status']})")
        worst = max((abs(a - c) for p, q in zip(w["waypoints"], native["waypoints"])
                     for a, c in zip(p, q)), default=0.0)
        if len(w["waypoints"]) != len(native["waypoints"]) or worst > 1e-4 * size:
            raise Failure(f"selfcheck {stem}: waypoints differ by {worst} (size {size})")
    print(f"  selfcheck: {len(web)} worlds, same M and waypoints as native")


def bench(b, base, query, label):
    sep = "&" if "?" in query else "?"
    b.navigate(base + query + sep + "frame_stats=120")
    summary = b.wait("the frame statistics", lambda: b.status("frame-stats"), timeout=300)
    print(f"  bench {label}: first world {b.status('first-world-ms')} ms after navigation")
    print("  " + summary.replace("\n", "\n  "))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("site")
    ap.add_argument("--out", required=True)
    ap.add_argument("--dpna", help="native dpna binary: compare ?selfcheck with it")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    ap.add_argument("--bench", action="store_true")
    args = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.makedirs(args.out, exist_ok=True)
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1", "-d", args.site],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}/"
    failed = False
    try:
        deadline = time.time() + 20
        while True:
            try:
                urllib.request.urlopen(base + "index.html")
                break
            except OSError:
                if time.time() > deadline:
                    raise Failure("the static server did not start")
                time.sleep(0.1)
        for label, query, backend in (("webgpu", "", "BrowserWebGpu"), ("webgl2", "?backend=gl", "Gl")):
            print(f"{label}:")
            b = Browser(args.chromium)
            try:
                if args.bench:
                    bench(b, base, query, label)
                else:
                    check_backend(b, base, query, backend, args.out, label)
                    if args.dpna and label == "webgpu":
                        selfcheck(b, base, args.dpna, root)
                if b.errors:
                    raise Failure(f"{label}: console errors:\n  " + "\n  ".join(b.errors[:10]))
            except Failure as e:
                print(f"FAIL {e}")
                failed = True
            finally:
                b.close()
    finally:
        os.kill(server.pid, signal.SIGTERM)
        server.wait()
    if failed:
        sys.exit(1)
    print("browser test passed")


if __name__ == "__main__":
    main()
