#!/usr/bin/python3
"""Checks a bench report as Chromium rendered it (its DOM after load):
every image decoded, every plot drew, and every number in the tables equals
the summary's value at the cell's data-key (JSON pointer), times data-scale.

    check_report.py DOM_HTML SUMMARY_JSON MIN_CELLS
"""
import json
import sys
from html.parser import HTMLParser


class Cells(HTMLParser):
    def __init__(self):
        super().__init__()
        self.cells, self.selfcheck, self._cell, self._pre, self.tables = [], None, None, False, set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "td" and "data-key" in a:
            self._cell = [a["data-key"], float(a.get("data-scale", "1")), ""]
        if tag == "pre" and a.get("id") == "trc-selfcheck":
            self._pre = True
            self.selfcheck = ""
        if tag == "table" and "id" in a:
            self.tables.add(a["id"])

    def handle_endtag(self, tag):
        if tag == "td" and self._cell:
            self.cells.append(self._cell)
            self._cell = None
        if tag == "pre":
            self._pre = False

    def handle_data(self, data):
        if self._cell:
            self._cell[2] += data
        if self._pre:
            self.selfcheck += data


def pointer(doc, p):
    for part in p.split("/")[1:]:
        part = part.replace("~1", "/").replace("~0", "~")
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    return doc


def main():
    dom, summary, min_cells = open(sys.argv[1]).read(), json.load(open(sys.argv[2])), int(sys.argv[3])
    p = Cells()
    p.feed(dom)
    errors = []
    try:
        check = json.loads(p.selfcheck or "")
    except ValueError:
        check = None
        errors.append("the page's self-check did not run: %r" % p.selfcheck)
    if check:
        if check["images"] == 0 or check["broken"]:
            errors.append("images: %d, broken: %s" % (check["images"], check["broken"]))
        if check["plots"] == 0 or check["empty_plots"]:
            errors.append("plots: %d, empty: %s" % (check["plots"], check["empty_plots"]))
    for t in ("table2", "equal_time", "estimate", "reference_noise"):
        if t not in p.tables:
            errors.append("no table " + t)
    if not any(t.startswith("speed_error_") for t in p.tables):
        errors.append("no speed_error_<scene> table")
    if len(p.cells) < min_cells:
        errors.append("only %d numeric cells, expected at least %d" % (len(p.cells), min_cells))
    for key, scale, text in p.cells:
        want = pointer(summary, key) * scale
        got = float(text.strip().rstrip("%").strip())
        if abs(got - want) > 1e-3 * max(abs(want), 1e-12) + 1e-12:
            errors.append("%s shows %s, summary has %r" % (key, text, want))
    if errors:
        print("\n".join(errors))
        return 1
    print("report ok: %d images, %d plots, %d cells checked" % (check["images"], check["plots"], len(p.cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
