"""`hovertop explore` and `simulate --animate` in a real browser (Playwright + system Chromium).

The explorer is started as a subprocess on a free loopback port, exactly as a user starts it;
the page is driven like a user drives it (keyboard and mouse on the sliders, a click on "fly").
The numbers read off the page are checked against hovertop's API computed here, and at the
paper's Fig. 2 height against the window the paper prints (7.1 < Omega_s < 19.3). Screenshots
go to tests/artifacts/ (ignored by git; HOVERTOP_ARTIFACTS overrides the folder).

Skipped, with the reason, where Playwright or a Chromium binary is missing (.ci/run installs
Debian's chromium; set HOVERTOP_CHROMIUM to use another binary).
"""

from __future__ import annotations

import math
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

playwright_sync = pytest.importorskip(
    "playwright.sync_api", reason="playwright is not installed (pip install '.[test]')"
)

import hovertop  # noqa: E402
from hovertop.equilibrium import equilibrium_mass  # noqa: E402
from hovertop.explore import free_port  # noqa: E402
from hovertop.fields.loop import CurrentLoop  # noqa: E402
from hovertop.stability import spin_windows  # noqa: E402
from hovertop.top import Top  # noqa: E402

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
SRC = Path(hovertop.__file__).resolve().parents[1]
ARTIFACTS = Path(os.environ.get("HOVERTOP_ARTIFACTS", Path(__file__).parent / "artifacts"))
#: JavaScript: every element matching a selector, looking inside open shadow roots (Bokeh 3
#: renders each widget and plot in its own shadow DOM).
_DEEP = """
(selector) => {
  const out = [];
  const walk = (root) => {
    root.querySelectorAll('*').forEach((el) => {
      if (el.matches(selector)) out.push(el);
      if (el.shadowRoot) walk(el.shadowRoot);
    });
  };
  walk(document);
  return out;
}
"""
#: Number of drawn (not white, not transparent) pixels of each 2-D canvas on the page.
_INKED_CANVASES = (
    "() => { const find = "
    + _DEEP.strip()
    + """;
  return find('canvas').map((c) => {
    const ctx = c.getContext('2d', {willReadFrequently: true});
    if (!ctx || !c.width || !c.height) return 0;
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) n++;
    }
    return n;
  });
}"""
)


def _chromium() -> str | None:
    for candidate in (
        os.environ.get("HOVERTOP_CHROMIUM"),
        shutil.which("chromium"),
        shutil.which("chromium-browser"),
        "/usr/bin/chromium",
    ):
        if candidate and Path(candidate).is_file():
            return candidate
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    path = _chromium()
    if path is None:
        pytest.skip(
            "no Chromium binary (apt-get install chromium, or set HOVERTOP_CHROMIUM): the "
            "browser tests need a real browser"
        )
    with playwright_sync.sync_playwright() as pw:
        try:
            b = pw.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        except Exception as exc:  # e.g. missing shared libraries in a container
            pytest.skip(f"Chromium at {path} does not start: {str(exc).splitlines()[0]}")
        yield b
        b.close()


@pytest.fixture(scope="module")
def explorer() -> Iterator[str]:
    """`hovertop explore --port P --no-browser` as a subprocess; yields its URL."""
    port = free_port()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "hovertop", "explore", "--port", str(port), "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in proc.stdout or []], daemon=True).start()
    try:
        first = lines.get(timeout=120)
    except queue.Empty:
        proc.kill()
        pytest.fail("hovertop explore printed no URL within 120 s")
    url = f"http://127.0.0.1:{port}/"
    # the command says where it serves, on loopback by default
    assert first.strip() == f"hovertop explore: serving {url} (Ctrl+C to stop)"
    yield url
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=20)
    if proc.stdout is not None:
        proc.stdout.close()


def _deep_attr(page: Any, selector: str, attr: str) -> str | None:
    value = page.evaluate(
        f"(sel) => {{ const e = ({_DEEP})(sel)[0]; return e ? e.getAttribute('{attr}') : null; }}",
        selector,
    )
    return None if value is None else str(value)


def _wait_attr_change(
    page: Any, selector: str, attr: str, old: str | None, timeout_ms: float
) -> None:
    page.wait_for_function(
        f"([sel, old]) => {{ const e = ({_DEEP})(sel)[0]; "
        f"return e && e.getAttribute('{attr}') !== old; }}",
        arg=[selector, old],
        polling="raf",
        timeout=timeout_ms,
    )


def _api_window(height: float) -> tuple[float, float]:
    """The spin window of the paper's disk top (a = 0.25 R) at ``height`` from the API."""
    loop = CurrentLoop()
    top = Top.disk(mass=equilibrium_mass(loop, height), radius=0.25)
    (w,) = spin_windows(top, loop.axial_field(height))
    return w.lower, w.upper


def test_explorer_page_sliders_and_fly(browser: Any, explorer: str) -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page = browser.new_page(viewport={"width": 1300, "height": 1150})
    problems: list[str] = []
    page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.goto(explorer)
    page.locator(".window-edges").first.wait_for(timeout=60_000)
    page.locator(".exact-done").first.wait_for(timeout=60_000)
    page.wait_for_timeout(500)  # let the canvases paint

    # the three plots rendered: canvases with ink on them
    inked = [n for n in page.evaluate(_INKED_CANVASES) if n > 1000]
    assert len(inked) >= 3, f"drawn canvases: {inked}"

    # at the Fig. 2 height the readout is the API's window and the paper's (Sec. 3)
    assert float(_deep_attr(page, ".window-edges", "data-height") or "nan") == 0.55
    lower = float(_deep_attr(page, ".window-edges", "data-lower") or "nan")
    upper = float(_deep_attr(page, ".window-edges", "data-upper") or "nan")
    api = _api_window(0.55)
    # the page prints repr() of the API's floats: equal to the last bit
    assert (lower, upper) == api
    # the paper prints 7.1 and 19.3: within half of the last quoted digit (as test_paper)
    assert abs(lower - 7.1) <= 0.05
    assert abs(upper - 19.3) <= 0.05
    page.screenshot(path=str(ARTIFACTS / "explorer.png"), full_page=True)

    # one key press on the height slider: the readout follows, to the API's value
    handle = page.locator(".noUi-handle").first
    handle.focus()
    latencies, server = [], []
    for _ in range(5):
        old = _deep_attr(page, ".window-edges", "data-height")
        start = time.perf_counter()
        page.keyboard.press("ArrowRight")
        _wait_attr_change(page, ".window-edges", "data-height", old, 10_000)
        latencies.append(1e3 * (time.perf_counter() - start))
        server.append(float(_deep_attr(page, ".latency", "data-ms") or "nan"))
    height = float(_deep_attr(page, ".window-edges", "data-height") or "nan")
    assert math.isclose(height, 0.55 + 5 * 0.0005, rel_tol=1e-12)  # five steps of 0.0005 R
    # a drag of the handle (the mouse): a larger move, checked against the API again
    box = handle.bounding_box()
    assert box is not None
    old = _deep_attr(page, ".window-edges", "data-height")
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + 120, box["y"] + box["height"] / 2, steps=6)
    page.mouse.up()
    _wait_attr_change(page, ".window-edges", "data-height", old, 10_000)
    page.wait_for_timeout(300)
    model_height = page.evaluate("() => Bokeh.documents[0].get_model_by_name('height').value")
    for _ in range(100):  # the last value of the drag reaches the readout
        if float(_deep_attr(page, ".window-edges", "data-height") or "nan") == model_height:
            break
        page.wait_for_timeout(50)
    height = float(_deep_attr(page, ".window-edges", "data-height") or "nan")
    assert height == model_height
    assert height > 0.56
    lower = float(_deep_attr(page, ".window-edges", "data-lower") or "nan")
    upper = float(_deep_attr(page, ".window-edges", "data-upper") or "nan")
    assert (lower, upper) == _api_window(height)
    report = (
        f"key press -> readout round trips (ms): {', '.join(f'{x:.0f}' for x in latencies)}; "
        f"server recompute (ms): {', '.join(f'{x:.1f}' for x in server)}"
    )
    (ARTIFACTS / "explorer_latency.txt").write_text(report + "\n")
    print(report)
    # The budget is 200 ms for a redraw. The server's recompute must meet it (its best of
    # five, so that one time slice lost to the other processes of a shared 2-core CI machine
    # does not fail it); the round trip (key event, websocket both ways, the DOM update,
    # polled once per animation frame) gets 1 s on such a machine: it is reported, and only
    # a page that stalls fails.
    assert min(server) < 200.0, report
    assert min(latencies) < 1000.0, report

    # fly: a busy state at once, then the 3-D animation of the flight in the page
    page.get_by_role("button", name="fly").click()
    page.locator(".fly-busy").first.wait_for(timeout=10_000)
    page.locator(".fly-done, .fly-error").first.wait_for(timeout=240_000)
    assert page.locator(".fly-error").count() == 0
    frame = page.frame_locator("iframe.flight-frame")
    frame.locator("#hovertop-flight .main-svg").first.wait_for(timeout=60_000)
    page.wait_for_timeout(1500)
    page.screenshot(path=str(ARTIFACTS / "explorer_flight.png"), full_page=True)
    assert not problems, problems
    page.close()


def test_animation_html_from_file_url(browser: Any, tmp_path: Path) -> None:
    """`simulate --animate FILE.html`: loads offline from file://, plays, scrubs."""
    from hovertop.cli import main

    out = tmp_path / "flight.html"
    status = main(
        [
            "simulate",
            "--height",
            "0.55",
            "--top-radius",
            "0.25",
            "--spin",
            "12",
            "--t-end",
            "20",
            "--sample-dt",
            "0.2",  # 100 samples, 100 frames: a small page for a loaded CI machine
            "--animate",
            str(out),
        ]
    )
    assert status == 0
    text = out.read_text()
    assert "<script src=" not in text.replace('<script src="data:', "")  # nothing from a CDN
    page = browser.new_page(viewport={"width": 1000, "height": 640})
    problems: list[str] = []
    page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.route("http*://**", lambda route: (problems.append(route.request.url), route.abort()))
    page.goto(out.as_uri(), wait_until="domcontentloaded", timeout=120_000)
    page.locator("#hovertop-flight .main-svg").first.wait_for(timeout=120_000)
    active = "() => document.getElementById('hovertop-flight')._fullLayout.sliders[0].active"
    assert page.evaluate(active) == 0
    page.get_by_text("▶ play").click()
    page.wait_for_function(f"() => ({active})() > 5", timeout=30_000)
    page.get_by_text("❚❚ pause").click()
    page.wait_for_timeout(300)
    paused = page.evaluate(active)
    page.wait_for_timeout(500)
    assert page.evaluate(active) == paused  # paused: the frame stays
    # the 3-D scene is drawn (WebGL canvas) and the cursor of the time series moved with it
    gl = page.evaluate(
        "() => [...document.querySelectorAll('#hovertop-flight canvas')]"
        ".filter(c => c.width > 0 && c.height > 0).length"
    )
    assert gl >= 1
    cursor_t = page.evaluate(
        "() => { const d = document.getElementById('hovertop-flight'); "
        "return d._fullData.filter(t => t.type === 'scatter' && t.x.length === 2)"
        ".map(t => t.x[0]); }"
    )
    assert len(cursor_t) == 3  # one cursor per time series
    assert len(set(cursor_t)) == 1  # all at the same time
    assert cursor_t[0] > 0  # which moved on from t = 0
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "animation.png"))
    assert not problems, problems
    page.close()
