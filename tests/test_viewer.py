"""The viewer page in headless Chromium (Debian's chromium, driven by Playwright)."""

from pathlib import Path

import numpy as np
import pytest
from conftest import bent_tubes, required_tool

from partmorph.errors import PartmorphError
from partmorph.io.gltf import write_glb
from partmorph.present.viewer import BUNDLE, write_viewer

CHROMIUM = Path("/usr/bin/chromium")
# Headless, software WebGL, and none of Chromium's background connections.
ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update",
    "--disable-sync",
]  # fmt: skip


@pytest.fixture
def page_dir(tmp_path) -> tuple[dict, Path]:
    required_tool(CHROMIUM, "apt-get install chromium")
    required_tool(BUNDLE, "npm ci && npm run build")
    X, F, _ = bent_tubes(m=4, seed=5)
    bent = np.stack([X[0], 0.5 * (X[0] + X[3]), X[3]])
    straight = np.stack([X[0], X[0], X[3]])
    write_glb(tmp_path / "a.glb", bent, F)
    write_glb(tmp_path / "b.glb", straight, F)
    frames = {"parts": bent, "linear": straight}
    return frames, write_viewer(
        tmp_path / "viewer",
        [("parts", "Ours", tmp_path / "a.glb"), ("linear", "M2", tmp_path / "b.glb")],
        "test pair",
        up=(0, 0, 1),
        view=(1, 0, 0),
    )


def test_the_page_plays_offline_without_errors(page_dir):
    from playwright.sync_api import sync_playwright

    frames, page_dir = page_dir
    problems = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        page = browser.new_page(viewport={"width": 640, "height": 480})
        page.on("console", lambda m: m.type == "error" and problems.append(m.text))
        page.on("pageerror", lambda e: problems.append(str(e)))
        page.on(
            "request", lambda r: r.url.startswith("http") and problems.append(r.url)
        )
        page.goto((page_dir / "index.html").as_uri())
        page.wait_for_selector("body[data-ready]", state="attached", timeout=30000)
        assert page.evaluate("document.body.dataset.ready") == "true"
        assert page.evaluate(
            "[...document.querySelectorAll('#method option')].map(o => o.textContent)"
        ) == ["Ours", "M2"]
        page.evaluate("window.partmorph.setAlpha(0)")
        start = page.locator("#view").screenshot()
        page.fill("#alpha", "1")
        page.dispatch_event("#alpha", "input")
        end = page.locator("#view").screenshot()
        assert page.text_content("#alpha-value") == "1.000"
        # Between frames the page mixes them linearly, as the .glb plays.
        page.evaluate("window.partmorph.setAlpha(0.75)")
        for method in ("parts", "linear"):
            got = page.evaluate(f"window.partmorph.vertex('{method}', 7)")
            want = 0.5 * (frames[method][1][7] + frames[method][2][7])
            np.testing.assert_allclose(got, want, atol=1e-5)
        ours = page.locator("#view").screenshot()
        page.select_option("#method", "linear")
        assert page.evaluate("document.querySelector('#method').value") == "linear"
        linear = page.locator("#view").screenshot()
        browser.close()
    assert start != end  # the shape moved
    assert ours != linear  # the toggle shows the other method
    assert not problems, problems


def test_a_missing_viewer_script_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("PARTMORPH_VIEWER_JS", str(tmp_path / "nowhere.js"))
    with pytest.raises(PartmorphError, match="npm ci && npm run build"):
        write_viewer(
            tmp_path / "v",
            [("parts", "Ours", tmp_path / "a.glb")],
            "t",
            (0, 0, 1),
            (1, 0, 0),
        )
    assert not (tmp_path / "v").exists()
