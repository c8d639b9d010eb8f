"""The run's report.html opened in a real headless browser (Chromium through Selenium, with
the driver Debian packages): every picture loads and every link leads to a file that is there."""

import pathlib
import shutil
import subprocess

import pytest

from drillsim_run import ROOT, SCENARIOS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    cmd = ["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "run",
           str(SCENARIOS / "vertical-stick-slip.toml"), "--skip", "bha", "--stop", "4", "--window", "2",
           "--record", "0.01", "--units", "field", "--out", str(out)]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out / "report.html"


def test_the_report_shows_the_case_its_indicators_and_every_picture(report):
    html = report.read_text()
    for part in ["<h1>vertical-stick-slip</h1>", "Indicators and risk levels", "stick-slip risk level",
                 "The case (drillsim check)", "time_series.png", "stick_slip_trend.png", "spectrum.png", "depth_log.png",
                 '<a href="depth_log.csv">',
                 '<a href="summary.json">']:
        assert part in html, part


@pytest.mark.skipif(not (CHROMIUM and DRIVER), reason="needs chromium and chromedriver (tests/run installs them)")
def test_the_report_opens_in_a_headless_browser_with_no_broken_picture_or_link(report):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"]:
        options.add_argument(flag)
    browser = webdriver.Chrome(service=Service(executable_path=DRIVER), options=options)
    try:
        browser.get(report.as_uri())
        assert browser.title == "vertical-stick-slip"
        images = browser.execute_script(
            "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth, i.naturalHeight])")
        assert len(images) >= 3, images
        for src, complete, width, height in images:
            assert complete and width > 0 and height > 0, f"{src} did not load: {images}"
        links = browser.execute_script("return Array.from(document.links).map(a => a.href)")
        assert links, "no links"
        for href in links:
            assert href.startswith("file://"), href
            target = pathlib.Path(href[len("file://"):])
            assert target.is_file(), f"broken link {href}"
            browser.get(href)
            assert "ERR_FILE_NOT_FOUND" not in browser.page_source, href
    finally:
        browser.quit()
