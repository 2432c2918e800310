"""The station's page in a real browser (headless Chromium through selenium): the feed
updates, the overlay and sidebar show the objects, a dragged object lands in a new cell,
Save crosses it, adds an episode and shows its picture, Place next and the keyboard's Save add another, a
restart with --resume keeps the cells, and auto mode collects the next placement alone.

``BIDEMOSYN_STATION_SCREENSHOT=PATH`` saves a screenshot of the page there (docs/figures)."""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

import pytest

CHROMEDRIVER = Path("/usr/bin/chromedriver")

pytestmark = pytest.mark.skipif(not CHROMEDRIVER.exists(), reason="needs /usr/bin/chromedriver "
                                "(apt-get install chromium chromium-driver)")


def _browser():
    os.environ.setdefault("SE_AVOID_STATS", "true")
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1500,1000"):
        opts.add_argument(arg)
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)


def _until(fn, timeout: float = 60.0, what: str = "", detail=lambda: ""):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = fn()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}: {detail()}")


def _class(driver, element_id: str) -> str:
    """The element's class attribute, "" while the page has not built it."""
    return driver.execute_script("const e = document.getElementById(arguments[0]); return e ? e.className : '';",
                                 element_id)


def _text(driver, element_id: str) -> str:
    """The element's text, "" while the page has not built it (rows are rebuilt on each state)."""
    return driver.execute_script("const e = document.getElementById(arguments[0]); return e ? e.textContent : '';",
                                 element_id)


def _start(demo: Path, out: Path, resume: bool):
    from bidemosyn.station.config import StationConfig
    from bidemosyn.station.server import Server
    from bidemosyn.station.station import Station

    st = Station(demo, out, StationConfig(port=0, sensor="ideal", formats=("zarr",)), resume=resume)
    return st, Server(st, "127.0.0.1", 0).start()


def _accepted_lines(out: Path) -> list[dict]:
    lines = [json.loads(s) for s in (out / "episodes.jsonl").read_text().splitlines() if s.strip()]
    return [r for r in lines if r["accepted"]]


def test_the_page_collects_and_a_resume_keeps_the_cells(twin_pouring, tmp_path):
    pytest.importorskip("starlette")
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    demo, _ = twin_pouring
    out = tmp_path / "run"
    st, server = _start(demo, out, resume=False)
    driver = _browser()
    try:
        driver.get(f"http://127.0.0.1:{server.port}/")
        frames = lambda: int(_text(driver, "frames") or 0)  # noqa: E731
        _until(lambda: frames() >= 3, what="feed frames")
        n0 = frames()
        _until(lambda: frames() >= n0 + 3, what="the feed to keep updating")
        view = _until(lambda: driver.execute_script("return state && setup && Object.keys(state.view.objects).length == 2"
                                                    " ? state.view : null"), what="both objects perceived")
        for name in ("bottle", "mug"):
            row = _text(driver, f"obj-{name}")
            assert "inside" in row, row
        start_cell = view["objects"]["bottle"]["cell"]
        setup = driver.execute_script("return setup")
        target = next(c for c in (0, 2, 15, 17) if c != start_cell)
        quad = setup["zones"]["bottle"]["cells"][target]
        goal = [sum(p[0] for p in quad) / 4, sum(p[1] for p in quad) / 4]
        src = view["objects"]["bottle"]["centre"]

        canvas = driver.find_element(By.ID, "feed")
        rect = driver.execute_script("const r = arguments[0].getBoundingClientRect(); return [r.width, r.height];", canvas)
        sx, sy = rect[0] / setup["width"], rect[1] / setup["height"]

        def offset(p):  # selenium offsets are from the element's centre, in CSS pixels
            return int(round(p[0] * sx - rect[0] / 2)), int(round(p[1] * sy - rect[1] / 2))

        version = driver.execute_script("return state.view_version")
        (ax, ay), (bx, by) = offset(src), offset(goal)
        ActionChains(driver).move_to_element_with_offset(canvas, ax, ay).click_and_hold() \
            .move_to_element_with_offset(canvas, (ax + bx) // 2, (ay + by) // 2) \
            .move_to_element_with_offset(canvas, bx, by).release().perform()
        moved = _until(lambda: driver.execute_script(
            "return state.view_version > arguments[0] && state.view.objects.bottle ? [state.view.objects.bottle.cell] : null",
            version), what="the dragged bottle perceived again", detail=lambda: driver.execute_script(
            "return [document.getElementById('error').textContent, state.view_version, state.view.error]"))
        assert moved == [target]
        _until(lambda: "here" in _class(driver, f"cov-bottle-{target}"), what="the bottle's cell marked in the grid")

        driver.find_element(By.ID, "save").click()
        _until(lambda: _text(driver, "accepted") == "1", what="the first accepted cycle")
        _until(lambda: "accepted" in _class(driver, f"cov-bottle-{target}"), what="the cell crossed")
        assert len(_accepted_lines(out)) == 1
        assert _accepted_lines(out)[0]["meta"]["cell"]["bottle"] == target
        shown = _until(lambda: driver.execute_script(  # the saved episode's picture beside the feed
            "const f = document.getElementById('last-figure'), i = document.getElementById('last-picture');"
            "return !f.hidden && i.complete && i.naturalWidth === setup.width ? i.dataset.capture : null"),
            what="the last save's picture")
        assert shown == _accepted_lines(out)[0]["capture"]

        driver.find_element(By.ID, "place-next").click()
        time.sleep(0.3)
        driver.find_element(By.TAG_NAME, "body").send_keys("s")  # the keyboard shortcut
        _until(lambda: _text(driver, "accepted") == "2", what="the second accepted cycle")
        cells = {r["meta"]["cell"]["bottle"] for r in _accepted_lines(out)}
        assert len(cells) == 2
        shot = os.environ.get("BIDEMOSYN_STATION_SCREENSHOT")
        if shot:
            time.sleep(1.0)
            driver.save_screenshot(shot)
    finally:
        server.stop()
        st.close(finalize=True)

    st, server = _start(demo, out, resume=True)
    try:
        assert set(st.run.coverage.collected_cells("bottle")) == cells
        driver.get(f"http://127.0.0.1:{server.port}/")
        for c in cells:
            _until(lambda: "accepted" in _class(driver, f"cov-bottle-{c}"),
                   what=f"cell {c} crossed after the resume", detail=lambda: driver.execute_script(
                       "return [setup && Object.keys(setup.zones), state && state.coverage, "
                       "document.getElementById('coverage').innerHTML.slice(0, 300)]"))
        assert _text(driver, "accepted") == "2"
        body = driver.find_element(By.TAG_NAME, "body")
        body.send_keys("a")  # auto mode: a cycle once the placed scene stands still in new cells
        _until(lambda: driver.execute_script("return state && state.auto"), what="auto mode on")
        body.send_keys("n")
        _until(lambda: _text(driver, "accepted") == "3", what="the auto cycle")
        body.send_keys("a")  # auto off: no cycle starts after this one
        _until(lambda: driver.execute_script("return state && !state.auto"), what="auto mode off")
    finally:
        driver.quit()
        server.stop()
        st.close(finalize=False)  # waits for a cycle still running
    lines = (out / "episodes.jsonl").read_text().splitlines()
    # every capture is in the dataset, accepted or rejected (an auto cycle may have started
    # before auto mode went off)
    assert (out / "zarr").is_dir() and len(list((out / "captures").iterdir())) == len([s for s in lines if s.strip()])
    assert len(_accepted_lines(out)) >= 3
    shutil.rmtree(out / "captures")
