"""Sphinx extension of the wtmrc book: each page's scripts once, and a valid colour mode.

sphinx-thebe (loaded by Jupyter Book even with ``launch_buttons.thebe: false``) adds its
inline ``const THEBE_JS_URL = ...`` script twice to every page, which the browser reports as
``SyntaxError: Identifier 'THEBE_JS_URL' has already been declared``. At
``html-page-context`` this extension drops repeated script entries (same source, same
attributes), keeping the first. It also gives the theme its default colour mode
(``default_mode = "light"``), without which the pydata theme logs "Got invalid theme mode"
on a first visit. .ci/check_pages.py fails on either console error.
"""

from __future__ import annotations


def _key(script):
    attributes = getattr(script, "attributes", {}) or {}
    # an inline script's filename is None or "" depending on who added it
    return getattr(script, "filename", None) or "", tuple(sorted((k, str(v)) for k, v in attributes.items()))


def _dedupe(app, pagename, templatename, context, doctree) -> None:
    scripts = context.get("script_files")
    if scripts:
        seen, kept = set(), []
        for script in scripts:
            key = _key(script)
            if key not in seen:
                seen.add(key)
                kept.append(script)
        context["script_files"] = kept
    context.setdefault("default_mode", "light")
    if not context.get("default_mode"):
        context["default_mode"] = "light"


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}

