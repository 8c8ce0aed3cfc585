#!/usr/bin/env python3
"""Fails on a broken internal link or a missing image.

    python3 docs/linkcheck.py                  # the built guide (docs/book) and the top-level Markdown
    python3 docs/linkcheck.py --no-python-api  # the same, links into docs/book/python-api/ skipped

In the built guide (run `mdbook build docs` first, then `docs/pyapi.sh`, which writes the
Python API reference into `docs/book/python-api/`), every relative `href` and `src` of every
HTML page must name a file inside the book, and every `#fragment` an `id` of its page. With
`--no-python-api` (a guide built without the Python package) the links into that folder are
counted, not followed, and its pages (if any) are not read; every other link is checked. In
README.md, CONTRIBUTING.md and CHANGELOG.md, every relative link and image must name a file
of the repository. Links with a scheme (https:, mailto:) are not followed. Python stdlib only.
"""

import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

ROOT = Path(__file__).resolve().parent.parent
BOOK = ROOT / "docs" / "book"
PYTHON_API = BOOK / "python-api"
TOP_LEVEL = ["README.md", "CONTRIBUTING.md", "CHANGELOG.md"]


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name == "id" and value:
                self.ids.add(value)
            if value and ((name == "href" and tag in ("a", "link")) or (name == "src" and tag in ("img", "script"))):
                self.refs.append((tag, value))


def external(ref):
    parts = urlsplit(ref)
    return bool(parts.scheme) or ref.startswith("//")


def check_book(errors, python_api=True):
    """Checks the built guide; returns the number of pages read and of links skipped."""
    if not BOOK.is_dir():
        errors.append(f"{BOOK} is missing: run `mdbook build docs` first")
        return 0, 0
    api = PYTHON_API.resolve()
    skipped = 0
    pages = {}
    for html in BOOK.rglob("*.html"):
        if not python_api and api in html.resolve().parents:
            continue
        page = Page()
        page.feed(html.read_text(encoding="utf-8"))
        pages[html.resolve()] = page
    for html, page in pages.items():
        if html.name in ("print.html", "404.html", "toc.html"):
            continue  # mdBook's generated pages: the same links as the chapters
        for tag, ref in page.refs:
            if external(ref):
                continue
            parts = urlsplit(ref)
            target = html if not parts.path else (html.parent / unquote(parts.path)).resolve()
            name = f"{html.relative_to(BOOK)}: <{tag}> {ref}"
            if api in target.parents or target == api:
                if not python_api:
                    skipped += 1
                    continue
                if not PYTHON_API.is_dir():
                    errors.append(f"{name}: {PYTHON_API} is missing: run `docs/pyapi.sh PYTHON` after `mdbook build docs`")
                    continue
            if BOOK.resolve() not in target.parents and target != BOOK.resolve():
                errors.append(f"{name}: points outside the book")
            elif target.is_dir():
                if not (target / "index.html").exists():
                    errors.append(f"{name}: directory without index.html")
            elif not target.exists():
                errors.append(f"{name}: no such file")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else set()
                if unquote(parts.fragment) not in ids:
                    errors.append(f"{name}: no id '{parts.fragment}' in {target.name}")
    return len(pages), skipped


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def check_markdown(errors):
    for name in TOP_LEVEL:
        path = ROOT / name
        if not path.exists():
            errors.append(f"{name}: missing")
            continue
        text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
        for ref in LINK.findall(text):
            if external(ref) or ref.startswith("#"):
                continue
            target = ROOT / unquote(urlsplit(ref).path)
            if not target.exists():
                errors.append(f"{name}: link {ref}: no such file")


def main():
    args = sys.argv[1:]
    if any(a != "--no-python-api" for a in args):
        print("usage: python3 docs/linkcheck.py [--no-python-api]", file=sys.stderr)
        return 2
    python_api = "--no-python-api" not in args
    errors = []
    pages, skipped = check_book(errors, python_api)
    check_markdown(errors)
    errors = list(dict.fromkeys(errors))  # a page may repeat a link (e.g. an image and its caption)
    for e in errors:
        print(f"linkcheck: {e}", file=sys.stderr)
    if errors:
        print(f"linkcheck: {len(errors)} broken link(s) or image(s)", file=sys.stderr)
        return 1
    note = f" ({skipped} link(s) into python-api/ not followed)" if skipped else ""
    print(f"linkcheck: {pages} pages of the guide and {len(TOP_LEVEL)} top-level files, no broken link or image{note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
