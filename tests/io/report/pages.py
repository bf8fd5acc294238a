"""Checks of a written report page the report tests share (a support module, no tests)."""

from __future__ import annotations

import base64
import re

IMG = 'src="data:image/png;base64,'
DATA_URI = re.compile(r"data:image/png;base64,[A-Za-z0-9+/=]+")


def read_page(path):
    """``(text, rest)``: the page's text, and the same without its embedded images."""
    text = path.read_text(encoding="utf-8")
    # base64 text can hold any four letters by chance ("http" about once per 17 M
    # characters), so links are looked for outside the embedded images
    return text, DATA_URI.sub("", text)


def assert_self_contained(text, rest):
    assert IMG in text
    assert "http" not in rest and "//" not in rest.replace("<!DOCTYPE html>", "")
    for tag in ("<script", "<link", "@import", "url("):
        assert tag not in rest, tag


def images_match_files(text, html_path):
    """Every embedded image is one of the PNG files written beside the page; their number."""
    pngs = {p.read_bytes() for p in html_path.parent.glob(f"{html_path.stem}_*.png")}
    found = [base64.b64decode(m[len("data:image/png;base64,") :]) for m in DATA_URI.findall(text)]
    assert found and all(f in pngs for f in found)
    assert len(pngs) == len(found)
    return len(found)
