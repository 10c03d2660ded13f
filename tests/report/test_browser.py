"""End to end: the report opens offline in headless Chromium and asks for nothing on the network.

Skipped when the ``playwright`` package or ``/usr/bin/chromium`` is missing (this test never
downloads a browser).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
SEED_IDS = ("000", "001", "002", "003", "004")


def _skip_reason() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright; never `playwright install`)"
    if not (os.path.exists(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        return f"{CHROMIUM} is missing (apt-get install chromium)"
    return None


@pytest.mark.skipif(_skip_reason() is not None, reason=_skip_reason() or "")
def test_report_renders_offline_in_chromium(built_report, tmp_path):
    from playwright.sync_api import sync_playwright

    path, _ = built_report
    attempted: list[str] = []

    def gate(route):
        url = route.request.url
        if url.startswith(("file:", "data:")):
            route.continue_()
        else:
            attempted.append(url)
            route.abort()

    shot = tmp_path / "report.png"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.route("**/*", gate)
            page.goto(path.resolve().as_uri(), wait_until="load")
            for seed in SEED_IDS:
                heading = page.locator(f"#seed-{seed} > h2")
                assert heading.is_visible(), seed
                assert heading.inner_text().startswith(f"Seed {seed}")
            # every embedded figure decoded (naturalWidth > 0), MathML laid out with height
            broken = page.evaluate("[...document.images].filter(i => !i.naturalWidth).length")
            assert broken == 0
            assert page.evaluate("document.images.length") >= 7
            h = page.evaluate("document.querySelector('math').getBoundingClientRect().height")
            assert h > 5
            # the contents: no two entries overlap on the page
            boxes = page.evaluate("[...document.querySelectorAll('nav li')].map(e => {"
                                  "const r = e.getBoundingClientRect();"
                                  "return [r.left, r.top, r.right, r.bottom]; })")
            assert len(boxes) >= 8
            for i, a in enumerate(boxes):
                for b in boxes[i + 1:]:
                    assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] - 0.5
                                and b[1] < a[3] - 0.5), (a, b)
            # a verdict line leads to its row: after the click the row is on screen
            link = page.locator("#verdicts ul.verdicts li a").first
            target = link.get_attribute("href")
            link.click()
            top = page.evaluate(f"document.getElementById({target[1:]!r}).getBoundingClientRect().top")
            assert 0 <= top < 900, top
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    assert attempted == [], attempted
    assert shot.stat().st_size > 100_000
    keep = os.environ.get("PENDULAB_REPORT_SCREENSHOT")
    if keep:  # e.g. PENDULAB_REPORT_SCREENSHOT=/tmp/report.png to look at it
        shutil.copy(shot, Path(keep))
