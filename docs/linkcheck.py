#!/usr/bin/env python3
"""Fails on a broken internal link or a missing image.

    python3 docs/linkcheck.py              # the built guide (docs/book) and the top-level Markdown

In the built guide (run `mdbook build docs` first), every relative `href` and `src` of every
HTML page must name a file inside the book, and every `#fragment` an `id` of its page. In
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


def check_book(errors):
    if not BOOK.is_dir():
        errors.append(f"{BOOK} is missing: run `mdbook build docs` first")
        return 0
    pages = {}
    for html in BOOK.rglob("*.html"):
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
    return len(pages)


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
    errors = []
    pages = check_book(errors)
    check_markdown(errors)
    errors = list(dict.fromkeys(errors))  # a page may repeat a link (e.g. an image and its caption)
    for e in errors:
        print(f"linkcheck: {e}", file=sys.stderr)
    if errors:
        print(f"linkcheck: {len(errors)} broken link(s) or image(s)", file=sys.stderr)
        return 1
    print(f"linkcheck: {pages} pages of the guide and {len(TOP_LEVEL)} top-level files, no broken link or image")
    return 0


if __name__ == "__main__":
    sys.exit(main())
