"""The report as a reader meets it: report.html and the report's own pages opened in
a real headless browser (Debian's Chromium through Selenium). Every figure and page
embedded in the report decodes, every page shows its tables and images, and no page
logs an error to the console. A screenshot of the report showing Fig. 1 is kept in
``.test-artefacts/`` (``SHEAR_TEST_ARTEFACTS`` to put it elsewhere)."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from analysis.report.figures.registry import FIGURES
from conftest import ROOT, TINY

pytestmark = [pytest.mark.workflow, pytest.mark.engine]
webdriver = pytest.importorskip("selenium.webdriver")
from selenium.webdriver.common.by import By  # noqa: E402

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
ARTEFACTS = Path(os.environ.get("SHEAR_TEST_ARTEFACTS", ROOT / ".test-artefacts"))
# Every embedded result: the image ones decode to a picture, the page ones hold a table.
CHECK_RESULTS = """
const done = arguments[arguments.length - 1];
const checks = Object.entries(window.results).map(async ([name, r]) => {
  if (r.mime_type.startsWith("image/")) {
    const img = new Image();
    img.src = r.data_uri;
    try { await img.decode(); } catch (e) { return [name, "does not decode"]; }
    return [name, img.naturalWidth > 0 ? "ok" : "zero width"];
  }
  const text = await (await fetch(r.data_uri)).text();
  return [name, r.mime_type === "text/html" && !text.includes("<table") ? "no table" : "ok"];
});
Promise.all(checks).then(done);
"""
PAGE_CONTENT = """return {tables: document.querySelectorAll("table").length,
  broken: Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).length}"""


@pytest.fixture(scope="module")
def browser():
    if not (Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists()):
        pytest.fail("Chromium and its driver are missing: run bash workflow/setup.sh --tests")
    options = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000"):
        options.add_argument(arg)
    options.binary_location = CHROMIUM
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=webdriver.ChromeService(CHROMEDRIVER), options=options)
    driver.set_script_timeout(60)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def report(tiny_run):
    target = tiny_run / "results" / "tiny" / "report.html"
    if not target.exists():
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", "-s",
                        str(ROOT / "Snakefile"), "--directory", str(tiny_run),
                        "--configfile", str(TINY), "--report", str(target)],
                       check=True, capture_output=True, text=True)
    return target


def console_errors(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def open_page(driver, path: Path) -> None:
    driver.get(path.as_uri())
    for _ in range(100):  # until the page (and the report's app) has rendered
        if driver.execute_script("return document.readyState") == "complete":
            break
        time.sleep(0.1)


def test_every_result_of_the_report_is_shown(browser, report):
    open_page(browser, report)
    checks = dict(browser.execute_async_script(CHECK_RESULTS))
    for name in FIGURES:
        assert f"results/tiny/figures/{name}.png" in checks, name
    for page in ("claims.html", "provenance.html", "error.html"):
        assert f"results/tiny/report/{page}" in checks, page
    assert {n: c for n, c in checks.items() if c != "ok"} == {}
    assert console_errors(browser) == []
    # what a reader sees: the menu's Figures, Main, then Fig. 1's eye: the figure shown
    for label in ("Figures", "Main"):
        click_menu(browser, label)
    row = browser.find_element(
        By.XPATH, "//tr[td[normalize-space(.)='results/tiny/figures/fig1.png']]")
    eye = row.find_element(By.XPATH, ".//a[@iconname='eye']")
    browser.execute_script("arguments[0].click()", eye)
    time.sleep(1)
    shown = browser.execute_script(
        "return Array.from(document.images).filter(i => i.src.startsWith('data:image/png')"
        " && i.complete && i.naturalWidth > 0).length")
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(ARTEFACTS / "report-fig1.png"))
    assert shown == 1
    assert console_errors(browser) == []


FIRST_PAGE = """const h = document.getElementById("headline");
if (!h) return null;
const fig = h.querySelector("img");
return {figure: fig && fig.complete ? fig.naturalWidth : 0,
  shown_width: fig ? fig.getBoundingClientRect().width : 0,
  rows: h.querySelectorAll("tr").length - 1,
  verdicts: Array.from(h.querySelectorAll("tr td:nth-child(2)")).map(td => td.textContent),
  top: h.getBoundingClientRect().top}"""


def test_the_first_page_leads_with_fig1_and_the_claims(browser, report):
    # What a reader sees on opening the report, before any click: Fig. 1 decoded at a
    # readable width, then one row per claim of claims.csv with its verdict.
    open_page(browser, report)
    time.sleep(1)
    first = browser.execute_script(FIRST_PAGE)
    assert first is not None, "the report's first page has no headline"
    claims = pd.read_csv(report.parent / "report" / "claims.csv")
    assert first["figure"] > 0 and first["shown_width"] >= 600, first
    assert first["rows"] == len(claims) and first["verdicts"] == list(claims["verdict"])
    assert first["top"] < 400  # under the title and one paragraph, above the pipeline
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(ARTEFACTS / "report-first-page.png"))
    assert console_errors(browser) == []


def click_menu(driver, label: str) -> None:
    """Click the entry ``label`` of the report's menu (the first element showing exactly
    that text, outside the workflow description) and let the app render."""
    menu_entry = f"(//*[normalize-space(text())='{label}'][not(ancestor::p)][not(self::script)])[1]"
    (entry,) = driver.find_elements(By.XPATH, menu_entry)
    driver.execute_script("arguments[0].click()", entry)
    time.sleep(1)


@pytest.mark.parametrize("page", ["claims.html", "provenance.html", "error.html"])
def test_each_report_page_shows_its_tables_and_images(browser, report, page):
    open_page(browser, report.parent / "report" / page)
    content = browser.execute_script(PAGE_CONTENT)
    assert content["tables"] >= 1 and content["broken"] == 0, content
    assert console_errors(browser) == []
