"""`quadload view` pages in a real browser (headless Chromium, Debian's package, through
Playwright): the demo's flights of both vehicles open without a console error, play, pause and
scrub work, the bodies are drawn at the pixels where the flight's CSV puts them (read here, not
through the viewer), the plotted clearances agree with a second, independent geometry, every
event is one click from its frame, extra panels appear from data alone, a world the project
does not ship (the window moved and its world box changed) is drawn right, and a flight of
10^4 frames stays responsive.

Timing is measured, never asserted tightly: the machine is a loaded 2-core CI host.
"""
import json
import math
import os
import statistics
from pathlib import Path

import numpy as np
import pytest

import viewer_browser as vb

# Where figures of this run go for people (page sizes, load and draw times), beside the pages.
FIGURES = "viewer_figures.json"


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("viewer")


@pytest.fixture(scope="module")
def demo(work):
    """The demo of the window scenario (its experiments and the progression of both vehicles),
    flown by our master as `quadload demo` flies it."""
    out = work / "demo"
    vb.run("demo", "--out", out, "--scenario", "window", "--no-gif", "--scenarios-dir", vb.REPO / "scenarios")
    return out


@pytest.fixture(scope="module")
def chromium():
    """One headless Chromium for the module's tests (each opens its own pages in it)."""
    with vb.browser() as (page, console):
        yield page, console


@pytest.fixture
def browser(chromium):
    page, console = chromium
    console.clear()
    yield page, console
    console.clear()


@pytest.fixture(scope="module")
def figures(work):
    data = {}
    yield data
    path = work / FIGURES
    path.write_text(json.dumps(data, indent=2))
    print(f"\nviewer figures: {path}\n{json.dumps(data, indent=2)}")


def flights_of(demo):
    load = sorted((demo / "window" / "runs").glob("*.csv"))
    plain = sorted((demo / "progression").glob("*/runs/*.csv"))
    assert len(load) == 12 and len(plain) == 6, (load, plain)
    return load, plain


def scenario_of(csv_path, demo):
    """The scenario file of a demo flight, chosen here from the folder it is in."""
    parts = csv_path.relative_to(demo).parts
    if parts[0] == "window":
        return vb.REPO / "scenarios" / "window.toml"
    stage = parts[1]
    return {
        "point": vb.REPO / "scenarios" / "quadrotor" / "window_point.toml",
        "box": vb.REPO / "scenarios" / "quadrotor" / "window_box.toml",
        "with_load": vb.REPO / "scenarios" / "window.toml",
    }[stage]


def test_every_demo_flight_opens_without_a_console_error(demo, work, figures, browser):
    load, plain = flights_of(demo)
    sizes, loads = {}, {}
    page, console = browser
    for csv_path in load + plain:
        html = vb.view(csv_path, work / "pages" / (csv_path.parent.parent.name + "_" + csv_path.stem + ".html"))
        console.clear()
        seconds = vb.open_page(page, html)
        assert vb.errors(console) == [], (csv_path, console)
        columns = vb.read_csv(csv_path)
        with_load = "plant.y_L" in columns
        assert page.evaluate("quadloadViewer.frames()") == len(columns["time"])
        panels = [p["id"] for p in page.evaluate("quadloadViewer.panels()")]
        assert panels == (["tracking", "clearance", "tension", "thrusts"] if with_load else ["tracking", "clearance", "thrusts"]), panels
        assert page.locator(".panel canvas").count() == len(panels)
        # The closest approach is always listed (the window has obstacles).
        assert page.locator("button.event.closest_approach").count() == 1
        assert page.locator("#facts tr").count() >= 5
        box = page.locator("#world").bounding_box()
        assert box["width"] > 300 and box["height"] > 200, box
        title = page.locator("#flight-title").inner_text()
        if csv_path.with_suffix(".json").is_file():
            record = json.loads(csv_path.with_suffix(".json").read_text())
            assert title.startswith("window: " + record["experiment"] + ", " + record["controller"]), title
        sizes[str(csv_path.relative_to(demo))] = html.stat().st_size
        loads[str(csv_path.relative_to(demo))] = {
            "in page ms (navigation start to drawn)": round(page.evaluate("quadloadViewer.loadMs"), 1),
            "goto to ready s": round(seconds, 3),
        }
    figures["demo page bytes"] = sizes
    figures["demo page load"] = loads


def world_check(page, csv_path, scenario_path, fractions, tmp_png=None):
    """Scrubs to each fraction of the flight and checks the screenshot: the quadrotor's and the
    load's colours at the pixels of their recorded centres, not where they are at a distant
    frame, the obstacles at their centroids, the outside of the world box; returns the frames
    checked."""
    columns = vb.read_csv(csv_path)
    scenario = vb.read_scenario(scenario_path)
    with_load = "plant.y_L" in columns
    n = len(columns["time"])
    # The projection is a similarity with z up (checked), then tied to the scenario's own
    # obstacles and world box below: an independent check of where the page draws.
    p00 = page.evaluate("quadloadViewer.project(0, 0)")
    p10 = page.evaluate("quadloadViewer.project(1, 0)")
    p01 = page.evaluate("quadloadViewer.project(0, 1)")
    scale = p10[0] - p00[0]
    assert scale > 20 and abs(p10[1] - p00[1]) < 1e-9 and abs(p01[0] - p00[0]) < 1e-9
    assert abs((p00[1] - p01[1]) - scale) < 1e-6, "z must point up at the same scale"
    # The similarity, applied here (one round trip checks it against the page's own).
    project = lambda y, z: (p00[0] + scale * y, p00[1] - scale * z)
    probe = page.evaluate("quadloadViewer.project(1.234, -0.567)")
    assert np.allclose(probe, project(1.234, -0.567), atol=1e-9), probe

    def centre(k):
        if with_load:
            return {"quadrotor": (columns["plant.y_Q"][k], columns["plant.z_Q"][k]), "load": (columns["plant.y_L"][k], columns["plant.z_L"][k])}
        return {"quadrotor": (columns["plant.y"][k], columns["plant.z"][k])}

    checked, seen = [], []
    for fraction in fractions:
        k = min(n - 1, int(round(fraction * (n - 1))))
        assert vb.scrub(page, k) == k
        img = vb.world_pixels(page)
        if tmp_png is not None and fraction == fractions[len(fractions) // 2]:
            page.locator("#world").screenshot(path=str(tmp_png))
        # Not blank: the world box, obstacles and bodies give several colours in quantity.
        packed = (img[..., 0] << 16) | (img[..., 1] << 8) | img[..., 2]
        colours, counts = np.unique(packed, return_counts=True)
        assert (counts > 50).sum() >= 4, "the canvas looks blank"
        here = centre(k)
        inside_canvas = lambda q: 2 <= q[0] < img.shape[1] - 2 and 2 <= q[1] < img.shape[0] - 2
        for body, (y, z) in here.items():
            q = project(y, z)
            # A body flung beyond the view (the world box grown by its own size) is not drawn.
            if inside_canvas(q):
                rgb = vb.pixel(img, q)
                assert vb.near(rgb, body), (csv_path.name, k, body, (y, z), rgb)
                seen.append((k, body))
        # Where the body was at a distant frame, it is not drawn now (unless something of the
        # same colour is there): find such a frame and check.
        for body, (y, z) in here.items():
            for j in range(n - 1, -1, -max(1, n // 50)):
                oy, oz = centre(j)[body]
                if math.hypot(oy - y, oz - z) > 0.6 and all(math.hypot(oy - cy, oz - cz) > 0.6 for cy, cz in here.values()):
                    q = project(oy, oz)
                    if inside_canvas(q) and inside_canvas(project(y, z)):
                        assert not vb.near(vb.pixel(img, q), body), (csv_path.name, k, body, "drawn where it was at frame", j)
                    break
        for vertices in vb.obstacles(scenario):
            c = vertices.mean(axis=0)
            q = project(*c)
            if 0 <= q[0] < img.shape[1] and 0 <= q[1] < img.shape[0]:
                rgb = vb.pixel(img, q)
                assert vb.near(rgb, "obstacle") or any(vb.near(rgb, b) for b in here), (c, rgb)
        world = scenario["bounds"]["world"]
        inside = project(world["y"][0] + 0.05, world["z"][1] - 0.05)
        outside = project(world["y"][0] - 0.05, world["z"][1] + 0.05)
        if outside[0] >= 0 and outside[1] >= 0:
            assert vb.near(vb.pixel(img, outside), "outside"), vb.pixel(img, outside)
        assert vb.near(vb.pixel(img, inside), "inside", tol=30), vb.pixel(img, inside)
        checked.append(k)
    # Most positions checked: a body leaves the view only when flung far from the world.
    assert len(seen) >= len(fractions) * len(centre(0)) // 2 + 1, seen
    return checked


def test_scrubbing_moves_the_bodies_to_the_positions_of_the_csv(demo, work, browser):
    load, plain = flights_of(demo)
    chosen = [demo / "window" / "runs" / "nominal_mpc_ours.csv", demo / "window" / "runs" / "tight_lqr_paper.csv"]
    chosen += [p for p in plain if p.parent.parent.name in ("box", "point") and p.stem == "lqr_ours"]
    assert len(chosen) == 4
    shots = work / "screenshots"
    shots.mkdir(exist_ok=True)
    page, console = browser
    for csv_path in chosen:
        html = vb.view(csv_path, work / "scrub" / (csv_path.parent.parent.name + "_" + csv_path.stem + ".html"))
        vb.open_page(page, html)
        png = shots / (csv_path.parent.parent.name + "_" + csv_path.stem + ".png")
        frames = world_check(page, csv_path, scenario_of(csv_path, demo), [0.0, 0.2, 0.35, 0.5, 0.7, 1.0], png)
        assert len(set(frames)) == 6
        page.screenshot(path=str(png.with_name(png.stem + "_page.png")), full_page=True)
        assert vb.errors(console) == []


def test_plotted_clearances_agree_with_an_independent_geometry(demo, work, browser):
    """Every body's clearance the page plots, against exact polygon distances computed here from
    the CSV and the scenario (including the slack cable's chord), at every frame where it is
    positive; and the closest approach is the frame of the least of them."""
    csv_path = demo / "window" / "runs" / "tight_lqr_paper.csv"  # slack, contact and a clear part
    columns = vb.read_csv(csv_path)
    assert columns["plant.cable_slack"].sum() > 0, "this flight should have a slack cable"
    scenario = vb.read_scenario(vb.REPO / "scenarios" / "window.toml")
    obstacles = vb.obstacles(scenario)
    html = vb.view(csv_path, work / "clearance.html")
    page, console = browser
    vb.open_page(page, html)
    plotted = {b: np.array(page.evaluate(f"quadloadViewer.series('clearance', '{b}')")) for b in ("quadrotor", "load", "link")}
    events = page.evaluate("quadloadViewer.events()")
    assert vb.errors(console) == []
    n = len(columns["time"])
    least = []
    for k in range(n):
        bodies = vb.load_vehicle_bodies(scenario, vb.row_at(columns, k))
        mins = []
        for name, polygon in bodies.items():
            d = min(vb.clearance(polygon, o) for o in obstacles)
            mins.append(plotted[name][k])
            if d > 1e-6:
                # f32 in the page: 1e-7 relative; the two geometries agree to rounding.
                assert abs(plotted[name][k] - d) < 1e-5 * max(1.0, d), (k, name, plotted[name][k], d)
            else:
                assert plotted[name][k] < 1e-5, (k, name, plotted[name][k])
        least.append(min(mins))
    closest = [e for e in events if e["kind"] == "closest_approach"]
    assert len(closest) == 1
    k_min = int(np.argmin(least))
    assert abs(closest[0]["start"] - columns["time"][k_min]) < 1e-9
    # Touches: the runs of frames where the least clearance is <= 0, as the page lists them.
    touching = np.array(least) <= 0
    runs = int(touching[0]) + int(np.sum(touching[1:] & ~touching[:-1]))
    assert runs >= 1 and len([e for e in events if e["kind"] == "touch"]) == runs


def test_events_are_one_click_from_their_frames(demo, work, browser):
    csv_path = demo / "window" / "runs" / "tight_lqr_paper.csv"
    columns = vb.read_csv(csv_path)
    slack = columns["plant.cable_slack"] != 0
    starts = [columns["time"][k] for k in range(len(slack)) if slack[k] and (k == 0 or not slack[k - 1])]
    html = vb.view(csv_path, work / "events.html")
    page, console = browser
    vb.open_page(page, html)
    buttons = page.locator("button.event.slack")
    assert buttons.count() == len(starts) >= 1
    for i, t in enumerate(starts):
        vb.scrub(page, 0)
        buttons.nth(i).click()
        assert page.evaluate("quadloadViewer.time()") == t
        # The slack cable is drawn as the red dashed chord at that frame.
        img = vb.world_pixels(page)
        red = np.all(np.abs(img - np.array([0xF0, 0x3E, 0x3E])) <= 20, axis=2).sum()
        assert red > 5, "no slack chord drawn"
    every = page.locator("button.event")
    for i in range(every.count()):
        vb.scrub(page, 0)
        every.nth(i).click()
        start = float(every.nth(i).get_attribute("data-start"))
        # The frame shown is the last one at or before the event's start.
        k = page.evaluate("quadloadViewer.frame()")
        assert columns["time"][k] <= start + 1e-6 and (k + 1 == len(slack) or columns["time"][k + 1] > start - 1e-6)
    # A click on a plot seeks to the time under the pointer.
    canvas = page.locator('.panel canvas[data-panel-id="tension"]')
    box = canvas.bounding_box()
    canvas.click(position={"x": box["width"] - 11, "y": box["height"] / 2})
    assert page.evaluate("quadloadViewer.frame()") > 0.9 * (len(slack) - 1)
    assert vb.errors(console) == []


def test_play_pause_speed_and_keys_drive_the_flight(demo, work, browser):
    csv_path = demo / "window" / "runs" / "nominal_lqr_ours.csv"
    html = vb.view(csv_path, work / "play.html")
    page, console = browser
    vb.open_page(page, html)
    assert page.evaluate("quadloadViewer.frame()") == 0
    page.select_option("#speed", "4")
    assert page.evaluate("quadloadViewer.speed()") == 4
    # Slowly (the whole flight takes 20 s of play), so a stalled host cannot reach the end
    # before the pause.
    page.select_option("#speed", "0.25")
    assert page.evaluate("quadloadViewer.speed()") == 0.25
    page.click("#play")
    page.wait_for_function("quadloadViewer.frame() > 5", timeout=60_000)
    assert page.locator("#play").inner_text() == "Pause"
    page.click("#play")
    assert not page.evaluate("quadloadViewer.playing()")
    held = page.evaluate("quadloadViewer.frame()")
    page.wait_for_timeout(300)
    assert page.evaluate("quadloadViewer.frame()") == held
    # The slider follows the time; the arrow keys step one frame.
    assert int(page.eval_on_selector("#scrub", "el => el.value")) == held
    page.locator("body").press("ArrowRight")
    assert page.evaluate("quadloadViewer.frame()") == held + 1
    page.locator("body").press("ArrowLeft")
    assert page.evaluate("quadloadViewer.frame()") == held
    # Played to the end, it stops at the last frame.
    vb.scrub(page, page.evaluate("quadloadViewer.frames()") - 5)
    page.locator("body").press(" ")
    page.wait_for_function("!quadloadViewer.playing()", timeout=60_000)
    assert page.evaluate("quadloadViewer.frame()") == page.evaluate("quadloadViewer.frames()") - 1
    assert vb.errors(console) == []


def test_an_extra_panel_appears_from_data_alone(demo, work, browser):
    csv_path = demo / "window" / "runs" / "nominal_mpc_ours.csv"
    columns = vb.read_csv(csv_path)
    html = vb.view(csv_path, work / "extra.html", "--panel", "pitch, commanded and flown=controller.phi_Q,plant.phi_Q")
    page, console = browser
    vb.open_page(page, html)
    panels = page.evaluate("quadloadViewer.panels()")
    assert panels[-1] == {"id": "extra-0", "title": "pitch, commanded and flown", "series": ["controller.phi_Q", "plant.phi_Q"]}
    shown = np.array(page.evaluate("quadloadViewer.series('extra-0', 'plant.phi_Q')"))
    assert np.allclose(shown, columns["plant.phi_Q"], rtol=1e-6, atol=1e-7)
    assert page.locator('.panel canvas[data-panel-id="extra-0"]').count() == 1
    assert vb.errors(console) == []


def shifted_world(demo, work, dy, dz):
    """The window scenario, its plan and a flown flight moved by (dy, dz), with a world box of
    another shape: a world the project does not ship (the physics does not change under a
    translation, so the moved flight is a flight of the moved world)."""
    src = vb.read_scenario(vb.REPO / "scenarios" / "window.toml")
    out = work / "shifted"
    out.mkdir(exist_ok=True)

    def toml_value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(float(v)) if isinstance(v, float) else str(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(toml_value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
        raise TypeError(v)

    s = json.loads(json.dumps(src))
    for o in s.get("obstacles", []):
        o["vertices"] = [[y + dy, z + dz] for y, z in o["vertices"]]
    for key in ("start", "goal"):
        s[key]["y_L"] = s[key].get("y_L", 0.0) + dy
        s[key]["z_L"] = s[key].get("z_L", 0.0) + dz
    world = s["bounds"]["world"]
    world["y"] = [world["y"][0] + dy - 0.5, world["y"][1] + dy + 0.3]
    world["z"] = [world["z"][0] + dz - 2.0, world["z"][1] + dz + 1.5]
    s["name"] = "window_moved"
    lines = []
    for key, value in s.items():
        if not isinstance(value, (dict, list)) or (isinstance(value, list) and value and not isinstance(value[0], dict)):
            lines.append(f"{key} = {toml_value(value)}")
    for key, value in s.items():
        if isinstance(value, dict):
            scalars = {k: v for k, v in value.items() if not isinstance(v, dict) or k == "world"}
            tables = {k: v for k, v in value.items() if isinstance(v, dict) and k != "world"}
            if scalars:
                lines.append(f"\n[{key}]")
                lines += [f"{k} = {toml_value(v)}" for k, v in scalars.items()]
            for k, v in tables.items():
                lines.append(f"\n[{key}.{k}]")
                lines += [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            for item in value:
                lines.append(f"\n[[{key}]]")
                lines += [f"{k} = {toml_value(v)}" for k, v in item.items()]
    scenario = out / "window_moved.toml"
    scenario.write_text("\n".join(lines) + "\n")

    def move_table(src_path, dst_path, y_cols, z_cols, corridor=False):
        text = src_path.read_text().splitlines()
        if corridor:
            # Sections: bodies, knots, lines; lines' offsets move with the obstacles.
            out_lines, header = [], None
            for line in text:
                cells = line.split(",")
                if line.startswith("time,knot,body"):
                    header = cells
                    out_lines.append(line)
                    continue
                if header and len(cells) == len(header) and not line.startswith(("body,", "knot,")):
                    row = dict(zip(header, cells))
                    n = (float(row["n_y"]), float(row["n_z"]))
                    row["offset"] = repr(float(row["offset"]) + n[0] * dy + n[1] * dz)
                    out_lines.append(",".join(row[h] for h in header))
                else:
                    out_lines.append(line)
            dst_path.write_text("\n".join(out_lines) + "\n")
            return
        header = text[0].split(",")
        rows = [line.split(",") for line in text[1:] if line.strip()]
        for r in rows:
            for i, name in enumerate(header):
                if name in y_cols:
                    r[i] = repr(float(r[i]) + dy)
                elif name in z_cols:
                    r[i] = repr(float(r[i]) + dz)
        dst_path.write_text(",".join(header) + "\n" + "\n".join(",".join(r) for r in rows) + "\n")

    plan = demo / "window" / "plan"
    move_table(plan / "reference.csv", out / "reference.csv", {"y_L"}, {"z_L"})
    move_table(plan / "corridor.csv", out / "corridor.csv", set(), set(), corridor=True)
    flight = demo / "window" / "runs" / "tight_lqr_paper.csv"
    moved = out / "flight.csv"
    move_table(
        flight,
        moved,
        {"plant.y_L", "plant.y_Q", "controller.y_L", "controller.y_L_ref"},
        {"plant.z_L", "plant.z_Q", "controller.z_L", "controller.z_L_ref"},
    )
    return moved, scenario, out


def test_a_world_the_project_does_not_ship_is_drawn_where_its_files_say(demo, work, browser):
    moved, scenario, out = shifted_world(demo, work, dy=-3.7, dz=2.45)
    html = vb.view(moved, work / "moved.html", "--reference", out / "reference.csv", "--scenario", scenario)
    page, console = browser
    vb.open_page(page, html)
    world_check(page, moved, scenario, [0.1, 0.3, 0.55, 0.8])
    assert vb.errors(console) == []
    # The same events as the unmoved flight (clearances do not change under a translation).
    original = vb.view(demo / "window" / "runs" / "tight_lqr_paper.csv", work / "unmoved.html")
    vb.open_page(page, original)
    before = page.evaluate("quadloadViewer.events()")
    vb.open_page(page, html)
    after = page.evaluate("quadloadViewer.events()")
    assert [(e["kind"], round(e["start"], 9)) for e in before] == [(e["kind"], round(e["start"], 9)) for e in after]


def test_ten_thousand_frames_stay_responsive(demo, work, figures, browser):
    """A flight of 10^4 frames (100 s at 10 ms: the window's plan, then hover at the goal)
    against one of about 500 in the same browser: the page loads, plays, and a frame draws in
    about the same time whatever the flight's length (only the current frame is drawn)."""
    ssp = work / "long_ssp"
    vb.run("ssp", "--controller", "lqr", "--reference", demo / "window" / "plan" / "reference.csv", "--out", ssp, "--variant", "ours")
    long_csv = work / "long.csv"
    vb.run("simulate", ssp / "QuadLoadLqr.ssp", "--stop-time", "100", "--gauss-seidel", "--output", long_csv)
    rows = len(vb.read_csv(long_csv)["time"])
    assert rows >= 10_000, rows
    long_html = vb.view(long_csv, work / "long.html", "--reference", demo / "window" / "plan" / "reference.csv")
    short_html = vb.view(demo / "window" / "runs" / "nominal_lqr_ours.csv", work / "short.html")
    result = {}
    page, console = browser
    for name, html in (("short", short_html), ("long", long_html)):
        seconds = vb.open_page(page, html)
        frames = page.evaluate("quadloadViewer.frames()")
        page.evaluate("quadloadViewer.resetStats()")
        rng = np.random.default_rng(28)
        for k in rng.integers(0, frames, 150):
            page.evaluate(f"quadloadViewer.seek({int(k)})")
        draws = page.evaluate("quadloadViewer.stats()")["recentDrawMs"]
        page.evaluate("quadloadViewer.resetStats()")
        page.evaluate("quadloadViewer.seek(0)")
        page.click("#play")
        page.wait_for_timeout(2000)
        page.click("#play")
        ticks = page.evaluate("quadloadViewer.stats()")["recentTickMs"]
        assert len(ticks) > 5, "the animation did not run"
        result[name] = {
            "frames": frames,
            "page bytes": html.stat().st_size,
            "load seconds (goto to ready)": round(seconds, 3),
            "load ms in page (navigation start to drawn)": round(page.evaluate("quadloadViewer.loadMs"), 1),
            "draw ms median": round(statistics.median(draws), 3),
            "draw ms max": round(max(draws), 3),
            "animation frame ms median": round(statistics.median(ticks), 3),
        }
        assert vb.errors(console) == []
    figures["10^4 frames against a demo flight"] = result
    # Generous: a loaded 2-core host may stall anything, but a frame's cost must not grow with
    # the flight's length, and the page must not take minutes.
    assert result["long"]["load seconds (goto to ready)"] < 60
    assert result["long"]["draw ms median"] < 4 * result["short"]["draw ms median"] + 2.0, result


def test_bad_input_is_refused_naming_the_file_and_what_was_expected(demo, work, browser):
    csv_path = demo / "window" / "runs" / "nominal_lqr_ours.csv"
    lonely = work / "lonely"
    lonely.mkdir(exist_ok=True)
    alone = lonely / "flight.csv"
    alone.write_text(csv_path.read_text())
    cases = []
    p = vb.run("view", alone, "--scenarios-dir", vb.REPO / "scenarios", check=False)
    cases.append((p, [str(alone), "reference", "--reference"]))
    bad = lonely / "bad.csv"
    text = csv_path.read_text().splitlines()
    text[3] = text[3].replace(",", ",x", 1)
    bad.write_text("\n".join(text) + "\n")
    p = vb.run("view", bad, "--reference", demo / "window" / "plan" / "reference.csv", check=False)
    cases.append((p, [f"{bad}:4", "expected a finite number"]))
    p = vb.run("view", demo / "window", check=False)
    cases.append((p, ["a folder"]))
    p = vb.run("view", csv_path, "--reference", demo / "progression" / "point" / "plan" / "reference.csv", "--scenario", vb.REPO / "scenarios" / "window.toml", check=False)
    cases.append((p, ["reference.csv", "y_L"]))
    p = vb.run("view", csv_path, "--panel", "no columns", check=False)
    cases.append((p, ["--panel", "TITLE=COLUMN"]))
    p = vb.run("view", csv_path, "--panel", "x=plant.nothing", "--out", work / "never.html", check=False)
    cases.append((p, [str(csv_path), "plant.nothing"]))
    p = vb.run("view", csv_path, "--thrust-limits", "5,1", check=False)
    cases.append((p, ["--thrust-limits", "F_MIN < F_MAX"]))
    for p, expected in cases:
        assert p.returncode != 0
        assert "panicked" not in p.stderr
        for part in expected:
            assert part in p.stderr, (part, p.stderr)
    assert not (work / "never.html").exists()
    # A scenario other than the planned one is viewed with a warning naming both.
    other = work / "other.toml"
    other.write_text((vb.REPO / "scenarios" / "window.toml").read_text() + "\n# edited\n")
    p = vb.run("view", csv_path, "--scenario", other, "--out", work / "other.html")
    assert "warning" in p.stderr and str(other) in p.stderr and "plan.json" in p.stderr


def test_the_reports_viewer_page_holds_every_flight_of_the_scenario(demo, work, figures, browser):
    """The page the demo's report links (`window/viewer.html`): one page, the twelve flights of
    the window's experiments listed, each selected in turn drawn without a console error, with
    as many frames as its CSV has rows and its bodies where the CSV puts them."""
    load, _ = flights_of(demo)
    html = demo / "window" / "viewer.html"
    assert html.is_file()
    report = (demo / "report.html").read_text()
    assert 'href="window/viewer.html"' in report
    assert "window/viewer.html" in (demo / "report.md").read_text()
    page, console = browser
    seconds = vb.open_page(page, html)
    assert vb.errors(console) == [], console
    ids = page.evaluate("quadloadViewer.flights")
    assert len(ids) == len(load) == page.locator("#flight-list a").count(), ids
    by_stem = {p.stem: p for p in load}
    for flight_id in ids:
        assert page.evaluate(f"quadloadViewer.select({json.dumps(flight_id)})") == flight_id
        csv_path = by_stem[flight_id]
        assert page.evaluate("quadloadViewer.frames()") == len(vb.read_csv(csv_path)["time"]), flight_id
        assert vb.errors(console) == [], (flight_id, console)
    # One flight checked pixel by pixel after the others were shown: selecting redraws it.
    chosen = demo / "window" / "runs" / "heavy_mpc_paper.csv"
    page.evaluate('quadloadViewer.select("heavy_mpc_paper")')
    world_check(page, chosen, vb.REPO / "scenarios" / "window.toml", [0.2, 0.6])
    figures["report viewer page"] = {"bytes": html.stat().st_size, "flights": len(ids), "goto to ready s": round(seconds, 3)}
