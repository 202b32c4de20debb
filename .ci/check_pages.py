"""Open every page of the built book in headless Chromium and check what a reader sees.

Usage: python .ci/check_pages.py [_build/html]

Fails (exit 1, one line per problem) when, on any page,
  * an <img> is not loaded or has naturalWidth 0, or a <figure> holds no <img>;
  * the rendered text (code blocks excluded) still holds a raw TeX delimiter
    (\\(, \\), \\[, \\] or $$) after MathJax ran;
  * the browser console shows an error (level SEVERE), e.g. a file that failed to load;
and when a figure of wtmrc.report.FIGURES is shown on no page.
Uses Debian's chromium and chromium-driver and the pinned selenium of
.ci/browser-requirements.txt; no network is needed (the pages load MathJax
from _static).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

ROOT = Path(__file__).resolve().parent.parent
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1280,1800")

# Text of the page outside code, after MathJax has typeset (or given up).
_JS_STATE = r"""
const done = arguments[arguments.length - 1];
const finish = () => {
  const main = document.querySelector('main') || document.body;
  const clone = main.cloneNode(true);
  clone.querySelectorAll('pre, code, script, style, mjx-container, .MathJax').forEach(e => e.remove());
  const imgs = Array.from(document.querySelectorAll('main img')).map(i => ({
      src: i.getAttribute('src'), complete: i.complete, w: i.naturalWidth}));
  const figs = Array.from(document.querySelectorAll('main figure')).map(f => f.querySelectorAll('img').length);
  done({text: clone.innerText, imgs: imgs, figs: figs, mathjax: typeof window.MathJax !== 'undefined'});
};
const wait = () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    MathJax.startup.promise.then(finish, finish);
  } else { finish(); }
};
if (document.readyState === 'complete') { setTimeout(wait, 50); } else { window.addEventListener('load', () => setTimeout(wait, 50)); }
"""

RAW_TEX = ("\\(", "\\)", "\\[", "\\]", "$$")


def _driver(profile: str):
    options = webdriver.ChromeOptions()
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(shutil.which("chromedriver") or "/usr/bin/chromedriver")
    driver = webdriver.Chrome(options=options, service=service)
    driver.set_script_timeout(60)
    return driver


def figure_files() -> list[str]:
    """The book's figures (``wtmrc.report.files()``), asked of the project's environment.

    This script runs in a venv of its own (selenium only); the package and its numerical
    dependencies live in the project's ``.venv``, which ``dev.py book`` has made.
    """
    python = ROOT / ".venv" / "bin" / "python"
    code = "import json; from wtmrc.report.figures import files; print(json.dumps(files()))"
    out = subprocess.run([str(python), "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout)


def check(html_dir: Path) -> list[str]:
    files = figure_files()
    pages = sorted(p for p in html_dir.rglob("*.html") if "_static" not in p.parts)
    if not pages:
        return [f"no HTML pages below {html_dir}"]
    problems, shown = [], set()
    profile = tempfile.mkdtemp(prefix="wtmrc-chromium-")
    driver = _driver(profile)
    try:
        for page in pages:
            name = page.relative_to(html_dir)
            driver.get(page.as_uri())
            state = driver.execute_async_script(_JS_STATE)
            for img in state["imgs"]:
                shown.add(Path(img["src"] or "").name.split("?")[0])
                if not img["complete"] or img["w"] == 0:
                    problems.append(f"{name}: image {img['src']} not loaded (naturalWidth {img['w']})")
            for k, n in enumerate(state["figs"]):
                if n == 0:
                    problems.append(f"{name}: figure {k + 1} holds no <img>")
            for token in RAW_TEX:
                at = state["text"].find(token)
                if at >= 0:
                    snippet = state["text"][max(0, at - 30):at + 30].replace("\n", " ")
                    problems.append(f"{name}: raw TeX {token!r} in the rendered text: ...{snippet}...")
                    break
            for entry in driver.get_log("browser"):
                if entry.get("level") == "SEVERE":
                    problems.append(f"{name}: console error: {entry.get('message')}")
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
    # Sphinx copies each figure to _images/ under its own name
    for missing in sorted(set(files) - shown):
        problems.append(f"registry figure {missing} is shown on no page")
    return problems


def main(argv: list[str]) -> int:
    html_dir = Path(argv[0]) if argv else ROOT / "_build" / "html"
    start = time.monotonic()
    problems = check(html_dir.resolve())
    n = len([p for p in html_dir.rglob("*.html") if "_static" not in p.parts])
    for line in problems:
        print(f"check_pages: {line}")
    print(f"check_pages: {n} pages, {len(problems)} problem(s), {time.monotonic() - start:.1f} s")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
