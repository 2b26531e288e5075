r"""The built documentation site, opened in a real browser (headless Chromium, selenium).

The site is built by ``sphinx-build -W -b html docs docs/_build/html``
(``docs/building.md``; CI builds it before the test suite) and read from
there, or from ``VIEWINV_DOCS_HTML``.  Each page is opened from ``file://``
and checked as a reader sees it: the maths is typeset by MathJax (no raw
``$...$`` or ``\(`` left in the visible text), every notebook page shows its
figures (loaded, non-zero width), the API page lists the public functions of
``viewinv.numeric``, the search finds "clocking angle", the console shows no
error, and no request leaves ``file://``.

Outside CI the tests are skipped, saying why, when Chromium, its driver,
selenium or the built site is missing; under ``CI=true`` that is a failure.
"""

import json
import os
import re
import shutil
from pathlib import Path

import pytest

import viewinv.numeric

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
SITE = Path(os.environ.get("VIEWINV_DOCS_HTML", ROOT / "docs" / "_build" / "html"))
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.py"))
CHROMEDRIVER = "/usr/bin/chromedriver"
#: Seconds to wait for a page's scripts (MathJax, the search) to finish.
PAGE_TIMEOUT = 60
#: Pages of the site that are not documents (indices) or need a query (search).
NOT_DOCUMENTS = {"genindex.html", "search.html", "py-modindex.html"}
#: Schemes a page may load from: its own files and inline data.
LOCAL_SCHEMES = ("file://", "data:", "blob:", "about:", "chrome")

#: Maths left untypeset in the visible text (code and typeset maths removed first).
RAW_MATH = re.compile(r"\$[^$\s][^$\n]*\$|\\\(|\\\[|\$\$")

VISIBLE_TEXT = """
const clone = document.body.cloneNode(true);
clone.querySelectorAll(
  'pre, code, kbd, script, style, noscript, textarea, mjx-container, .highlight'
).forEach((e) => e.remove());
return clone.textContent;
"""

WAIT_FOR_PAGE = """
const done = arguments[arguments.length - 1];
const mathjax = window.MathJax && window.MathJax.startup && window.MathJax.startup.promise;
(mathjax || Promise.resolve()).then(() => done(true), (e) => done(String(e)));
"""

IMAGES = """
return Array.from(document.querySelectorAll('article img')).map(
  (img) => [img.getAttribute('src'), img.complete, img.naturalWidth]
);
"""


def _unavailable(reason: str):
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"{reason} (required under CI=true)")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _unavailable("selenium is not installed (it is in the [test] extra)")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = CHROMEDRIVER if Path(CHROMEDRIVER).is_file() else shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        _unavailable(
            "no Chromium or chromedriver (Debian: apt-get install chromium chromium-driver)"
        )
    if not (SITE / "index.html").is_file():
        _unavailable(f"no built site at {SITE} (sphinx-build -W -b html docs docs/_build/html)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(flag)
    options.add_argument("--window-size=1280,1600")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    driver.set_script_timeout(PAGE_TIMEOUT)
    driver.set_page_load_timeout(PAGE_TIMEOUT)
    yield driver
    driver.quit()


def _open(driver, page: str) -> None:
    """Open ``page`` of the site and wait until MathJax (if the page has maths) is done."""
    driver.get((SITE / page).resolve().as_uri())
    assert driver.execute_async_script(WAIT_FOR_PAGE) is True, page


def _console_errors(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def _remote_requests(driver) -> list[str]:
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    return [u for u in urls if not u.startswith(LOCAL_SCHEMES)]


def _documents() -> list[str]:
    if not SITE.is_dir():
        return []
    pages = (p.relative_to(SITE).as_posix() for p in SITE.rglob("*.html"))
    return sorted(p for p in pages if not p.startswith("_") or p.startswith("_generated/"))


DOCUMENTS = [p for p in _documents() if p not in NOT_DOCUMENTS]


def test_the_site_has_every_page():
    if not DOCUMENTS:
        _unavailable(f"no built site at {SITE}")
    for page in ("index.html", "getting-started.html", "api/numeric.html", "api/symbolic.html"):
        assert page in DOCUMENTS
    for command in ("verify", "formal", "count", "invariants", "locate", "demo"):
        assert f"{command}.html" in DOCUMENTS
    notebooks = [p for p in DOCUMENTS if p.startswith("_generated/notebooks/")]
    assert notebooks == [f"_generated/notebooks/{p.stem}.html" for p in NOTEBOOKS]


@pytest.mark.parametrize("page", DOCUMENTS or ["index.html"])
def test_page_renders_its_maths_offline_without_console_errors(browser, page):
    _open(browser, page)
    text = browser.execute_script(VISIBLE_TEXT)
    raw = sorted(set(RAW_MATH.findall(text)))
    assert raw == [], f"{page}: maths left untypeset: {raw[:5]}"
    if browser.execute_script("return document.querySelectorAll('span.math, div.math').length"):
        typeset = browser.execute_script("return document.querySelectorAll('mjx-container').length")
        assert typeset > 0, f"{page}: maths on the page but nothing typeset by MathJax"
    assert _console_errors(browser) == [], page
    assert _remote_requests(browser) == [], f"{page}: requests leaving file://"


def test_the_derivations_are_typeset(browser):
    _open(browser, "_generated/derivations.html")
    assert browser.execute_script("return document.querySelectorAll('mjx-container').length") > 50


@pytest.mark.parametrize("notebook", [p.stem for p in NOTEBOOKS])
def test_notebook_page_shows_its_figures(browser, notebook):
    _open(browser, f"_generated/notebooks/{notebook}.html")
    images = browser.execute_script(IMAGES)
    assert images, f"{notebook}: no figure on the page"
    broken = [src for src, complete, width in images if not complete or width == 0]
    assert broken == [], f"{notebook}: figures not loaded: {broken}"
    assert _console_errors(browser) == []


def test_api_page_lists_the_public_functions_of_numeric(browser):
    _open(browser, "api/numeric.html")
    ids = set(
        browser.execute_script(
            "return Array.from(document.querySelectorAll('dt[id]'), (d) => d.id)"
        )
    )
    for name in viewinv.numeric.__all__:
        assert f"viewinv.numeric.{name}" in ids, f"api/numeric.html does not document {name}"
    shown = browser.execute_script(VISIBLE_TEXT)
    assert "identify_and_locate" in shown
    assert "catalog2invariant" in shown


def test_the_search_finds_clocking_angle(browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get((SITE / "search.html").resolve().as_uri() + "?q=clocking+angle")
    # Results are appended one by one; the summary line is written when the search has finished.
    WebDriverWait(browser, PAGE_TIMEOUT).until(
        lambda d: (
            d.find_elements(By.CSS_SELECTOR, "#search-results p.search-summary")
            and d.find_element(By.CSS_SELECTOR, "#search-results p.search-summary").text
        )
    )
    results = browser.find_elements(By.CSS_SELECTOR, "#search-results ul.search li")
    titles = " | ".join(r.text.split("\n", 1)[0] for r in results)
    assert len(results) >= 3, titles
    assert "clocking angle" in titles.lower(), titles
    assert _console_errors(browser) == []


# -- the checks themselves can fail (no browser needed) ---------------------


@pytest.mark.parametrize(
    ("text", "raw"),
    [
        ("the rank $2d + 1$ of Eq. 18", ["$2d + 1$"]),
        (r"the rank \(2d + 1\) of Eq. 18", ["\\("]),
        ("$$\nx = 1\n$$", ["$$", "$$"]),
        ("the rank 2d + 1 of Eq. 18, typeset", []),
        ("a price of 5 $ and 6 $", []),
    ],
)
def test_raw_maths_is_found(text, raw):
    assert RAW_MATH.findall(text) == raw


class _Log:
    def __init__(self, urls):
        self.entries = [
            {
                "message": json.dumps(
                    {
                        "message": {
                            "method": "Network.requestWillBeSent",
                            "params": {"request": {"url": u}},
                        }
                    }
                )
            }
            for u in urls
        ]

    def get_log(self, kind):
        assert kind == "performance"
        return self.entries


def test_requests_leaving_file_urls_are_found():
    local = ["file:///site/index.html", "data:image/png;base64,AAAA"]
    assert _remote_requests(_Log(local)) == []
    assert _remote_requests(_Log([*local, "https://cdn.example/mathjax.js"])) == [
        "https://cdn.example/mathjax.js"
    ]
