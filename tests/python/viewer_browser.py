"""Helpers of the viewer's browser tests: headless Chromium through Playwright, the flight's
CSV and scenario read independently of the viewer, and the bodies' exact clearances computed
again here (a second geometry, plain numpy) to check the numbers the page plots.
"""
import csv
import math
import subprocess
import tempfile
import time
import tomllib
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = Path("/usr/bin/chromium")
# Flags that work on this project's machines (no GPU, no network, no first-run dialogs).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 1000}

# The page's colours (viewer.js), as RGB.
COLOURS = {
    "quadrotor": (0x1C, 0x6D, 0xD0),
    "load": (0xE8, 0x59, 0x0C),
    "obstacle": (0x86, 0x8E, 0x96),
    "outside": (0xE9, 0xEC, 0xEF),
    "inside": (0xFF, 0xFF, 0xFF),
}


def quadload() -> Path:
    exe = REPO / "target" / "release" / "quadload"
    if not exe.is_file():
        pytest.fail(f"{exe} does not exist: run `cargo build --release -p quadload-cli`", pytrace=False)
    return exe


def run(*args, check=True, timeout=600):
    """Runs quadload with `args` from the repository; returns the completed process."""
    p = subprocess.run([str(quadload()), *map(str, args)], cwd=REPO, capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        pytest.fail(f"quadload {' '.join(map(str, args))} failed:\n{p.stderr}", pytrace=False)
    return p


def view(result, out, *extra):
    """`quadload view RESULT --out OUT` (the page's path)."""
    run("view", result, "--out", out, "--scenarios-dir", REPO / "scenarios", *extra)
    return Path(out)


@contextmanager
def browser():
    """A fresh headless Chromium (its own profile) with one page; yields (page, console), where
    console collects every console message and uncaught error as (type, text)."""
    from playwright.sync_api import sync_playwright

    if not CHROMIUM.is_file():
        pytest.fail(f"{CHROMIUM} is missing: run scripts/setup.sh (it installs Debian's chromium)", pytrace=False)
    with tempfile.TemporaryDirectory(prefix="quadload-chromium-") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=str(CHROMIUM),
            args=CHROMIUM_ARGS,
            headless=True,
            viewport=VIEWPORT,
            device_scale_factor=1,
        )
        try:
            page = context.new_page()
            page.set_default_timeout(60_000)
            console = []
            page.on("console", lambda m: console.append((m.type, m.text)))
            page.on("pageerror", lambda e: console.append(("pageerror", str(e))))
            # Nothing may be fetched: the page is self-contained.
            page.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file:") else route.abort())
            yield page, console
        finally:
            context.close()


def open_page(page, path):
    """Loads the page and waits for the viewer; returns the wall time to ready (s)."""
    started = time.perf_counter()
    page.goto(Path(path).resolve().as_uri())
    page.wait_for_function("window.quadloadViewer && window.quadloadViewer.ready === true")
    return time.perf_counter() - started


def errors(console):
    return [m for m in console if m[0] in ("error", "pageerror")]


def scrub(page, frame):
    """Moves the page's scrub slider to `frame` as a person's drag does (value, input event);
    returns the frame the viewer shows."""
    page.eval_on_selector(
        "#scrub",
        "(el, k) => { el.value = String(k); el.dispatchEvent(new Event('input', {bubbles: true})); }",
        frame,
    )
    return page.evaluate("quadloadViewer.frame()")


def world_pixels(page):
    """A screenshot of the world canvas as an RGB array (rows = CSS pixels at scale 1)."""
    from io import BytesIO

    from PIL import Image

    png = page.locator("#world").screenshot()
    return np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)


def pixel(img, xy):
    x, y = int(math.floor(xy[0])), int(math.floor(xy[1]))
    return tuple(img[y, x])


def near(rgb, name, tol=12):
    return all(abs(a - b) <= tol for a, b in zip(rgb, COLOURS[name]))


def read_csv(path):
    """The master's CSV as {column: numpy array}."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array([[float(c) for c in r] for r in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


def read_scenario(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


# --- an independent geometry: placed boxes and exact convex-polygon distances -------------


def box(centre, angle, width, height):
    c, s = math.cos(angle), math.sin(angle)
    hw, hh = width / 2, height / 2
    return np.array([[centre[0] + c * x - s * y, centre[1] + s * x + c * y] for x, y in ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))])


def _point_segment(p, a, b):
    d = b - a
    L = d @ d
    t = 0.0 if L == 0 else min(1.0, max(0.0, (p - a) @ d / L))
    return float(np.linalg.norm(p - (a + t * d)))


def _separated(a, b):
    """Whether convex polygons a and b (vertex arrays) have a separating axis (SAT)."""
    for poly in (a, b):
        n = len(poly)
        for i in range(n):
            e = poly[(i + 1) % n] - poly[i]
            if e @ e == 0:
                continue
            axis = np.array([-e[1], e[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return True
    return False


def clearance(body, obstacle):
    """Exact distance between two convex polygons (0 when they meet; the viewer plots a signed
    distance, negative inside, which this check compares only where it is positive)."""
    if not _separated(body, obstacle):
        return 0.0
    best = math.inf
    for p, q in ((body, obstacle), (obstacle, body)):
        for v in p:
            for i in range(len(q)):
                best = min(best, _point_segment(v, q[i], q[(i + 1) % len(q)]))
    return best


def load_vehicle_bodies(scenario, row):
    """The quadrotor's, the load's and the link's boxes at a recorded row of the load vehicle:
    the quadrotor at its recorded centre, the link the chord between the two centres."""
    b = scenario["bodies"]
    load = np.array([row["plant.y_L"], row["plant.z_L"]])
    quad = np.array([row["plant.y_Q"], row["plant.z_Q"]])
    length = float(np.linalg.norm(quad - load))
    diameter = b.get("link", {}).get("diameter", 0.01)
    return {
        "quadrotor": box(quad, row["plant.phi_Q"], b["quadrotor"]["width"], b["quadrotor"]["height"]),
        "load": box(load, row["plant.phi_L"], b["load"]["width"], b["load"]["height"]),
        "link": box((load + quad) / 2, row["plant.phi_L"], diameter, length),
    }


def obstacles(scenario):
    return [np.array(o["vertices"], dtype=float) for o in scenario.get("obstacles", [])]


def row_at(columns, k):
    return {n: v[k] for n, v in columns.items()}
