#!/usr/bin/env python3
"""The viewer in headless Chromium, under WebGPU and under forced WebGL2.

Serves web/dist on 127.0.0.1 (a free port) and drives Debian's
/usr/bin/chromium with Playwright (PyPI; no `playwright install`: the
driver in the wheel drives the system browser), with a device pixel ratio
of 1. For each mode:

  webgpu  --enable-unsafe-webgpu --enable-features=Vulkan --use-angle=vulkan
          --use-vulkan=swiftshader, and ?backend=webgpu: WebGPU on SwiftShader
  gl      no WebGPU flags, and ?backend=gl: wgpu's WebGL2 backend (ANGLE on
          SwiftShader)

it checks, each page waiting for document.body.dataset.ready (a missing
ready, "error", a panic in the console, an uncaught page error or a WebGPU
validation message fails):

  * ?ui=0&size=640x360&time=1.25&frames=5 with view final, reflection and
    refraction against `water-viewer render --size 640x360 --time 1.25
    [--view ...]` on lavapipe: the canvas is not blank, and mean absolute
    difference, share of pixels off by more than 16, and FLIP stay in BOUNDS;
  * the backend and clip mode the page reports (and prints in its panel);
  * an OBJ with its MTL, dropped as a drop event with the files' bytes,
    replaces the scene (the red material shows); a dropped .json is a preset;
  * a click on the water in the height view: pushes are counted, the water
    moves on WebGPU (compute) and stays flat on WebGL2 (no compute);
  * the full page (panel and view): GPU times per pass where the browser has
    timestamps, Save preset downloads JSON, Load preset takes it back through
    the file dialog, Screenshot downloads the 3D view as a PNG.

Usage: test_browser.py --viewer PATH/water-viewer --compare PATH/image-compare
                       [--dist web/dist] [--out DIR] [--modes webgpu,gl]
Exit code 0 when every check passed; the last line is "N passed, N failed".
Outside CI a missing browser, Playwright or build is a printed skip; with
CI set it is a failure.
"""

import argparse
import base64
import functools
import http.server
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")

# The browser's frame against the native one, per view. Measured (see the
# README): WebGPU final mad 0.9, over_16 0.6 %, FLIP 0.018; WebGL2 likewise;
# the bounds leave about twice that. They differ by rasterizer (SwiftShader
# against llvmpipe: coverage of edges, texture filtering and mip selection
# of the DU/DV and normal maps, float rounding), and on WebGL2 by clipping
# (discard in the fragment shader against hardware clip distances).
BOUNDS = {
    "final": {"mad": 3.0, "over_16": 0.04, "flip_mean": 0.05},
    "reflection": {"mad": 3.0, "over_16": 0.04, "flip_mean": 0.05},
    "refraction": {"mad": 3.0, "over_16": 0.04, "flip_mean": 0.05},
}

BASE_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
MODES = {
    # With these WebGPU frames reach screenshots (--enable-unsafe-webgpu
    # alone gives an adapter whose frames never do), and WebGL2 is gone.
    "webgpu": {
        "args": ["--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-angle=vulkan", "--use-vulkan=swiftshader"],
        "query": "backend=webgpu",
        "backend": "BrowserWebGpu",
        "clip": "hardware",
        "compute": True,
    },
    "gl": {"args": [], "query": "backend=gl", "backend": "Gl", "clip": "discard", "compute": False},
}

SIZE = (640, 360)
TIME = 1.25


def in_ci():
    return bool(os.environ.get("CI"))


class Results:
    def __init__(self):
        self.items = []

    def check(self, name, ok, detail=""):
        self.items.append((name, bool(ok), detail))
        print(f"{'PASS' if ok else 'FAIL'} {name}{': ' + detail if detail else ''}", flush=True)
        return bool(ok)

    def summary(self):
        passed = sum(1 for _, ok, _ in self.items if ok)
        return passed, len(self.items) - passed


def serve(directory):
    class Quiet(http.server.SimpleHTTPRequestHandler):
        extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".wasm": "application/wasm"}

        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=directory)
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd, f"http://127.0.0.1:{httpd.server_address[1]}"


def compare(tool, a, b, diff=None):
    cmd = [tool, a, b] + (["--diff", diff] if diff else [])
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def stats(tool, a):
    return json.loads(subprocess.run([tool, "--stats", a], check=True, capture_output=True, text=True).stdout)


def native_frames(viewer, out_dir):
    """`water-viewer render` of each compared view, on lavapipe as in CI."""
    env = dict(os.environ)
    env.setdefault("WGPU_BACKEND", "vulkan")
    env.setdefault("WGPU_ADAPTER_NAME", "llvmpipe")
    frames = {}
    for view in BOUNDS:
        path = os.path.join(out_dir, f"native-{view}.png")
        subprocess.run(
            [viewer, "render", "--size", f"{SIZE[0]}x{SIZE[1]}", "--time", str(TIME), "--view", view, "--out", path],
            check=True,
            env=env,
        )
        frames[view] = path
    return frames


def obj_with_mtl():
    """A red box standing in a hilly grid, with its colour from an MTL file."""
    n = 12
    lines = ["mtllib dropped.mtl", "o dropped_terrain", "usemtl ground"]
    for z in range(n + 1):
        for x in range(n + 1):
            y = 0.8 * ((x - n / 2) ** 2 + (z - n / 2) ** 2) / (n * n / 4) - 0.3
            lines.append(f"v {x - n / 2:.3f} {y:.4f} {z - n / 2:.3f}")
    for z in range(n):
        for x in range(n):
            a = z * (n + 1) + x + 1
            lines.append(f"f {a} {a + n + 1} {a + 1}")
            lines.append(f"f {a + 1} {a + n + 1} {a + n + 2}")
    base = (n + 1) * (n + 1)
    lines.append("usemtl red")
    for x, y, z in [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1), (-1, 2, -1), (1, 2, -1), (1, 2, 1), (-1, 2, 1)]:
        lines.append(f"v {x} {y} {z}")
    for f in [(1, 2, 3, 4), (5, 8, 7, 6), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 8, 4), (4, 8, 5, 1)]:
        lines.append("f " + " ".join(str(base + i) for i in f))
    obj = ("\n".join(lines) + "\n").encode()
    mtl = b"newmtl ground\nKd 0.35 0.6 0.3\nnewmtl red\nKd 1 0 0\n"
    return obj, mtl


DROP_JS = """
(files) => {
  const dt = new DataTransfer();
  for (const [name, b64] of files) {
    const bytes = Uint8Array.from(atob(b64), c => c.charCodeAt(0));
    dt.items.add(new File([bytes], name, { type: "application/octet-stream" }));
  }
  return dt;
}
"""


class Page:
    """One page load: console and errors collected, ready awaited."""

    def __init__(self, browser, base_url, query, viewport, results, label, timeout_s=90):
        self.results, self.label = results, label
        self.console, self.errors = [], []
        self.context = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]}, device_scale_factor=1)
        self.page = self.context.new_page()
        self.page.on("console", lambda m: self.console.append(f"[{m.type}] {m.text}"))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        # Playwright intercepts file dialogs only once a listener exists, and
        # turns that on asynchronously: on a busy page a listener added just
        # before the click (expect_file_chooser) comes too late.
        self.page.on("filechooser", lambda chooser: None)
        self.url = f"{base_url}/index.html?{query}"
        t0 = time.monotonic()
        self.page.goto(self.url)
        try:
            self.page.wait_for_function(
                "['1', 'error'].includes(document.body.dataset.ready)", timeout=timeout_s * 1000
            )
        except Exception as e:  # a timeout: the checks below say what was missing
            self.errors.append(f"no ready after {timeout_s} s ({type(e).__name__})")
        self.load_s = time.monotonic() - t0
        self.data = self.dataset()
        self.report = json.loads(self.data.get("report") or "null") or {}

    def dataset(self):
        return self.page.evaluate("({...document.body.dataset})")

    def check_healthy(self, expect):
        r, label = self.results, self.label
        ok = r.check(f"{label}: ready", self.data.get("ready") == "1", self.data.get("error", "") + "; ".join(self.errors))
        self.check_console()
        adapter = self.report.get("adapter") or {}
        r.check(f"{label}: backend {expect['backend']}", adapter.get("backend") == expect["backend"], json.dumps(adapter))
        r.check(
            f"{label}: clip mode {expect['clip']}",
            self.report.get("active_clip") == expect["clip"] and expect["clip"] in self.data.get("backend", ""),
            f"{self.report.get('active_clip')}; panel line: {self.data.get('backend')}",
        )
        return ok

    def check_console(self):
        bad = [c for c in self.console if "panicked at" in c or "Error while parsing WGSL" in c or "is invalid" in c]
        bad += [c for c in self.console if c.startswith("[error]")]
        self.results.check(f"{self.label}: no panic or error in the console", not bad and not self.errors, "; ".join(bad + self.errors)[:800])

    def canvas_png(self, path):
        self.page.locator("#the_canvas").screenshot(path=path)
        return path

    def wait(self, js, timeout_s=20):
        try:
            self.page.wait_for_function(js, timeout=timeout_s * 1000)
            return True
        except Exception:
            return False

    def frames_after(self, n=3, timeout_s=20):
        """Waits until the 3D view has rendered `n` more frames."""
        start = int(self.dataset().get("frames") or 0)
        return self.wait(f"Number(document.body.dataset.frames || 0) >= {start + n}", timeout_s)

    def drop(self, files):
        payload = [[name, base64.b64encode(data).decode()] for name, data in files]
        dt = self.page.evaluate_handle(DROP_JS, payload)
        canvas = self.page.locator("#the_canvas")
        for kind in ("dragenter", "dragover", "drop"):
            canvas.dispatch_event(kind, {"dataTransfer": dt})

    def button(self, label):
        """Centre of a panel button, scrolling the panel until it is in view
        and has stopped moving (egui scrolls smoothly over several frames)."""
        last = None
        for _ in range(40):
            rects = json.loads(self.dataset().get("buttons") or "{}")
            if label in rects:
                if rects[label] == last:
                    x, y, w, h = last
                    return x + w / 2, y + h / 2
                last = rects[label]
            else:
                self.page.mouse.move(150, 400)
                self.page.mouse.wheel(0, 300)
            self.page.wait_for_timeout(400)
        return None

    def close(self):
        with open(os.path.join(OUT, f"{self.label.replace(' ', '_').replace(':', '')}.console.txt"), "w") as f:
            f.write(self.url + "\n" + "\n".join(self.console + [f"[pageerror] {e}" for e in self.errors]) + "\n")
        self.context.close()


def pixels_changed(tool, before, after, out_dir, name):
    """Share of pixels that changed by more than 16 in any channel."""
    return compare(tool, before, after, os.path.join(out_dir, name))["over_16"]


def run_mode(pw, mode, base_url, native, args, r, timings):
    m = MODES[mode]
    browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=BASE_ARGS + m["args"])
    try:
        # --- The frame against the native one, three views.
        first = None
        for view in BOUNDS:
            q = f"{m['query']}&ui=0&size={SIZE[0]}x{SIZE[1]}&time={TIME}&frames=5&view={view}"
            p = Page(browser, base_url, q, SIZE, r, f"{mode} {view}")
            timings[f"{mode} {view} load to ready s"] = round(p.load_s, 2)
            if view == "final":
                timings[f"{mode} ready_ms (performance.now)"] = p.report.get("ready_ms")
            if p.check_healthy(m):
                shot = p.canvas_png(os.path.join(OUT, f"{mode}-{view}.png"))
                s = stats(args.compare, shot)
                # (The refraction from above is half clear colour: only what lies under the water.)
                r.check(f"{mode} {view}: canvas not blank", s["distinct"] > 1000 and s["dominant"] < 0.7, json.dumps(s))
                c = compare(args.compare, native[view], shot, os.path.join(OUT, f"{mode}-{view}-flip.png"))
                METRICS[f"{mode} {view}"] = c
                b = BOUNDS[view]
                within = all(c[k] <= b[k] for k in b)
                r.check(
                    f"{mode} {view}: agrees with `water-viewer render`",
                    within,
                    f"mad {c['mad']:.3f} (<= {b['mad']}), over_16 {c['over_16']:.4f} (<= {b['over_16']}), "
                    f"FLIP {c['flip_mean']:.4f} (<= {b['flip_mean']})",
                )
            if view == "final":
                first = p
            else:
                p.close()

        # --- Files dropped on the page: an OBJ with its MTL, then a preset.
        p = first
        before = os.path.join(OUT, f"{mode}-final.png")
        obj, mtl = obj_with_mtl()
        p.drop([("dropped.obj", obj), ("dropped.mtl", mtl)])
        ok = p.wait("document.body.dataset.scene === 'dropped.obj'")
        p.frames_after(3)
        d = p.dataset()
        r.check(f"{mode} drop: the OBJ replaces the scene", ok and not d.get("sceneError"), f"scene {d.get('scene')!r}, error {d.get('sceneError')!r}")
        after = p.canvas_png(os.path.join(OUT, f"{mode}-dropped.png"))
        changed = pixels_changed(args.compare, before, after, OUT, f"{mode}-dropped-diff.png")
        red = red_share(after)
        r.check(f"{mode} drop: the picture is the new scene, red box from the MTL", changed > 0.3 and red > 0.002, f"{changed:.1%} of pixels changed, {red:.2%} red")
        preset = json.dumps({"fresnel_power": 4.0}).encode()
        p.drop([("look.json", preset)])
        ok = p.wait("document.body.dataset.fresnelPower === '4'")
        r.check(f"{mode} drop: a .json is a preset", ok, f"fresnel_power {p.dataset().get('fresnelPower')}, message {p.dataset().get('message')!r}")
        p.check_console()
        p.close()

        # --- A click on the water (height view: the simulated surface as grey).
        q = f"{m['query']}&ui=0&size={SIZE[0]}x{SIZE[1]}&frames=5&view=height"
        p = Page(browser, base_url, q, SIZE, r, f"{mode} push")
        if p.check_healthy(m):
            still = p.canvas_png(os.path.join(OUT, f"{mode}-height-before.png"))
            p.page.mouse.click(SIZE[0] * 0.5, SIZE[1] * 0.8)
            p.wait("Number(document.body.dataset.pushes) >= 1", 10)
            p.page.wait_for_timeout(1500)
            p.frames_after(3)
            d = p.dataset()
            moved = p.canvas_png(os.path.join(OUT, f"{mode}-height-after.png"))
            # Flat water is one grey (the most common colour); rings break it up.
            c = compare(args.compare, still, moved, os.path.join(OUT, f"{mode}-height-diff.png"))
            flat_before, flat_after = c["a"]["dominant"], c["b"]["dominant"]
            r.check(f"{mode} push: the click is a push", int(d.get("pushes") or 0) >= 1, f"pushes {d.get('pushes')}")
            detail = (
                f"simulation {d.get('simulation')}, steps last frame {d.get('simSteps')}, flat grey {flat_before:.1%} "
                f"of the view before, {flat_after:.1%} after, mad {c['mad']:.3f}"
            )
            if m["compute"]:
                r.check(
                    f"{mode} push: the simulation runs and the water moves",
                    d.get("simulation") == "true" and flat_before > 0.3 and flat_after < flat_before - 0.1,
                    detail,
                )
            else:
                r.check(
                    f"{mode} push: no compute, no simulation, the water stays flat",
                    d.get("simulation") == "false" and flat_before > 0.3 and c["mad"] < 0.01,
                    detail,
                )
        p.check_console()
        p.close()

        # --- The whole page: panel, GPU times, presets, screenshot.
        viewport = (1280, 800)
        q = f"{m['query']}&time={TIME}&frames=5"
        p = Page(browser, base_url, q, viewport, r, f"{mode} page")
        if p.check_healthy(m):
            page_png = os.path.join(OUT, f"{mode}-page.png")
            p.page.screenshot(path=page_png)
            if m["backend"] == "BrowserWebGpu":
                ok = p.wait("!!document.body.dataset.gpu", 30)
                gpu = json.loads(p.dataset().get("gpu") or "{}")
                r.check(f"{mode} page: GPU time per pass (timestamps)", ok and (gpu.get("water") or 0) > 0, json.dumps(gpu))
                p.page.screenshot(path=page_png)
            else:
                r.check(f"{mode} page: no GPU times without timestamps", "gpu" not in p.dataset(), "")
            # Save preset: a download of the --params JSON.
            at = p.button("Save preset")
            saved = None
            if r.check(f"{mode} page: Save preset button found", at is not None):
                with p.page.expect_download(timeout=15000) as dl:
                    p.page.mouse.click(*at)
                path = os.path.join(OUT, f"{mode}-preset.json")
                dl.value.save_as(path)
                saved = json.load(open(path))
                r.check(f"{mode} page: Save preset downloads the parameters", dl.value.suggested_filename.endswith(".json") and "fresnel_power" in saved, dl.value.suggested_filename)
            # Load preset: the same file, changed, through the file dialog.
            at = p.button("Load preset")
            if r.check(f"{mode} page: Load preset button found", at is not None) and saved:
                saved["fresnel_power"] = 2.5
                path = os.path.join(OUT, f"{mode}-preset-edited.json")
                json.dump(saved, open(path, "w"))
                with p.page.expect_file_chooser(timeout=15000) as fc:
                    p.page.mouse.click(*at)
                fc.value.set_files(path)
                ok = p.wait("document.body.dataset.fresnelPower === '2.5'")
                r.check(f"{mode} page: Load preset reads the picked file", ok, p.dataset().get("message", ""))
            # Screenshot: a download of the 3D view as PNG.
            at = p.button("Screenshot")
            if r.check(f"{mode} page: Screenshot button found", at is not None):
                with p.page.expect_download(timeout=30000) as dl:
                    p.page.mouse.click(*at)
                path = os.path.join(OUT, f"{mode}-screenshot-download.png")
                dl.value.save_as(path)
                s = stats(args.compare, path)
                size = (p.report.get("view_size") or [0, 0])
                from_png = png_size(path)
                r.check(
                    f"{mode} page: Screenshot downloads the 3D view",
                    dl.value.suggested_filename.endswith(".png") and s["distinct"] > 200 and from_png[0] > 100 and from_png[1] == size[1],
                    f"{dl.value.suggested_filename} {from_png[0]}x{from_png[1]}, view {size}, {s['distinct']} colours",
                )
        p.check_console()
        p.close()
    finally:
        browser.close()


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def red_share(path):
    """Share of strongly red pixels (the dropped scene's red box)."""
    out = subprocess.run(
        [ARGS.compare, "--stats", path, "--red"], check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out)["red"]


OUT = None
ARGS = None
METRICS = {}


def main():
    global OUT, ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--dist", default=os.path.join(HERE, "dist"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--viewer", required=True, help="the native water-viewer binary (for `render`)")
    ap.add_argument("--compare", required=True, help="the image-compare binary (crates/water-web)")
    ap.add_argument("--modes", default="webgpu,gl")
    args = ARGS = ap.parse_args()
    OUT = args.out or tempfile.mkdtemp(prefix="water-web-test-")
    os.makedirs(OUT, exist_ok=True)

    missing = []
    if not os.path.exists(CHROMIUM):
        missing.append(f"{CHROMIUM} (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing.append("playwright (pip install playwright)")
    for what, path in [("the web build", os.path.join(args.dist, "water_web_bg.wasm")), ("water-viewer", args.viewer), ("image-compare", args.compare)]:
        if not os.path.exists(path):
            missing.append(f"{what}: {path}")
    if missing:
        if in_ci():
            print("FAIL browser test: CI is set and something is missing: " + "; ".join(missing))
            print("0 passed, 1 failed")
            sys.exit(1)
        print("skipping the browser test (not in CI): missing " + "; ".join(missing))
        sys.exit(0)

    r, timings = Results(), {}
    t0 = time.monotonic()
    native = native_frames(args.viewer, OUT)
    timings["native renders s"] = round(time.monotonic() - t0, 2)
    httpd, base_url = serve(args.dist)
    try:
        with sync_playwright() as pw:
            for mode in args.modes.split(","):
                t1 = time.monotonic()
                try:
                    run_mode(pw, mode, base_url, native, args, r, timings)
                except Exception as e:  # a crash of the test itself is a failure
                    r.check(f"{mode}: ran to the end", False, repr(e))
                timings[f"{mode} s"] = round(time.monotonic() - t1, 2)
    finally:
        httpd.shutdown()
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump({"metrics": METRICS, "bounds": BOUNDS, "timings": timings, "checks": r.items}, f, indent=2)
    for k, v in METRICS.items():
        print(f"metric {k}: mad_rgb {[round(x, 3) for x in v['mad_rgb']]}, mad {v['mad']:.3f}, over_16 {v['over_16']:.4f}, over_48 {v['over_48']:.4f}, FLIP {v['flip_mean']:.4f}")
    print("timings " + json.dumps(timings))
    print(f"artifacts in {OUT}")
    passed, failed = r.summary()
    print(f"{passed} passed, {failed} failed")
    sys.exit(0 if failed == 0 and passed > 0 else 1)


if __name__ == "__main__":
    main()
