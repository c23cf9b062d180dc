#!/usr/bin/python3
"""Render an ffteleop report (Markdown) as one self-contained HTML page.

Used by `ffteleop report` and `ffteleop run` (lab/report/html_report.cpp) to write report.html
next to report.md. Python-Markdown (Debian's python3-markdown) with the `tables` and
`fenced_code` extensions; a small style sheet is embedded; the page title is the text
of the first heading. Image and link targets are kept as the Markdown has them
(relative), so the HTML belongs in the Markdown's directory: --out defaults to it.

A report holds strings from recordings (command lines, host names, scenario names),
which anyone who can write a recording chooses. So no HTML in the Markdown is passed
through: raw tags come out as text. The rendered page is then rebuilt from a short
list of the tags and attributes Markdown itself produces, with every text and attribute
escaped and only relative, http(s) and mailto targets kept for links and images.

Prints the path written on stdout. Errors: one line on stderr, exit 1 (bad input) or 2
(bad arguments). An image the page links to but that does not exist is a warning.
"""

import argparse
import html
import os
import re
import sys
from html.parser import HTMLParser

PROG = "markdown_to_html.py"

try:
    import markdown
except ImportError:  # reported in main(), so that --help still works
    markdown = None

EXTENSIONS = ("tables", "fenced_code")

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       line-height: 1.45; color: #1d1d1f; max-width: 72rem; margin: 2rem auto;
       padding: 0 1.5rem; }
h1, h2, h3 { line-height: 1.2; margin-top: 1.8em; }
h1 { border-bottom: 2px solid #d0d0d7; padding-bottom: .3em; }
h2 { border-bottom: 1px solid #e2e2e8; padding-bottom: .2em; }
table { border-collapse: collapse; margin: 1em 0; display: block; overflow-x: auto;
        font-size: .92em; }
th, td { border: 1px solid #d0d0d7; padding: .3em .6em; text-align: left;
         vertical-align: top; }
th { background: #f1f1f5; }
tr:nth-child(even) td { background: #fafafc; }
code { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace;
       font-size: .9em; background: #f1f1f5; padding: .05em .25em; border-radius: 3px; }
pre { background: #f6f6f9; border: 1px solid #e2e2e8; border-radius: 4px;
      padding: .7em 1em; overflow-x: auto; }
pre code { background: none; padding: 0; }
img { max-width: 100%; height: auto; display: block; margin: .8em 0; }
"""

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>{style}</style>
</head>
<body>
{body}
</body>
</html>
"""


class InputError(Exception):
    """The Markdown cannot be read or the HTML cannot be written."""


# What the page keeps of the rendered HTML: the tags Python-Markdown (with EXTENSIONS)
# writes and, for each, the attributes it may carry.
ALLOWED_TAGS = {
    "a": ("href", "title"), "blockquote": (), "br": (), "code": ("class",), "em": (),
    "h1": ("id",), "h2": ("id",), "h3": ("id",), "h4": ("id",), "h5": ("id",), "h6": ("id",),
    "hr": (), "img": ("src", "alt", "title"), "li": (), "ol": ("start",), "p": (), "pre": (),
    "strong": (), "table": (), "tbody": (), "td": ("align", "style"), "th": ("align", "style"),
    "thead": (), "tr": (), "ul": (),
}
VOID_TAGS = {"br", "hr", "img"}
URL_ATTRIBUTES = {"href", "src"}
SAFE_SCHEMES = {"http", "https", "mailto"}
SAFE_STYLE = re.compile(r"text-align: *(left|right|center);?")
SAFE_CLASS = re.compile(r"language-[A-Za-z0-9_+.-]+")


def is_safe_url(url):
    """A relative target, or one whose scheme is http, https or mailto."""
    # Browsers ignore control characters and spaces inside a scheme ("java\tscript:").
    squeezed = re.sub(r"[\x00-\x20\x7f]+", "", url)
    m = re.match(r"^([a-zA-Z][a-zA-Z0-9+.-]*):", squeezed)
    if m is None:
        return True  # relative, a fragment, or //host/... (the page's own scheme)
    return m.group(1).lower() in SAFE_SCHEMES


def is_safe_attribute(tag, name, value):
    if name not in ALLOWED_TAGS.get(tag, ()):
        return False
    if name in URL_ATTRIBUTES:
        return is_safe_url(value)
    if name == "style":
        return SAFE_STYLE.fullmatch(value.strip()) is not None
    if name == "class":
        return SAFE_CLASS.fullmatch(value) is not None
    return True


class _Sanitizer(HTMLParser):
    """Rebuilds rendered HTML from ALLOWED_TAGS only, every text and value escaped.

    A tag not on the list is dropped (its text is kept, as text); a script or style
    element's content is text too, since it is not parsed as markup here."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.out = []
        self._open = []

    def _start(self, tag, attrs, close):
        if tag not in ALLOWED_TAGS:
            return
        kept = "".join(f' {name}="{html.escape(value, quote=True)}"'
                       for name, value in attrs
                       if value is not None and is_safe_attribute(tag, name, value))
        self.out.append(f"<{tag}{kept}{' /' if close else ''}>")
        if tag not in VOID_TAGS and not close:
            self._open.append(tag)

    def handle_starttag(self, tag, attrs):
        self._start(tag, attrs, close=False)

    def handle_startendtag(self, tag, attrs):
        self._start(tag, attrs, close=tag in VOID_TAGS)

    def handle_endtag(self, tag):
        if tag in ALLOWED_TAGS and tag not in VOID_TAGS and tag in self._open:
            while self._open:
                top = self._open.pop()
                self.out.append(f"</{top}>")
                if top == tag:
                    break

    def handle_data(self, data):
        # As Python-Markdown escapes code: & < > and the double quote.
        self.out.append(html.escape(data, quote=False).replace('"', "&quot;"))

    def close(self):
        super().close()
        while self._open:
            self.out.append(f"</{self._open.pop()}>")


def sanitize(body):
    """Rendered HTML with nothing but ALLOWED_TAGS, their safe attributes and text."""
    sanitizer = _Sanitizer()
    sanitizer.feed(body)
    sanitizer.close()
    return "".join(sanitizer.out)


def make_converter():
    """Python-Markdown with EXTENSIONS and no raw HTML: tags in the text stay text."""
    md = markdown.Markdown(extensions=list(EXTENSIONS), output_format="html")
    md.preprocessors.deregister("html_block")
    md.inlinePatterns.deregister("html")
    return md


class _Collector(HTMLParser):
    """The text of the first heading and the src of every image in rendered HTML."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.title = None
        self.images = []
        self._in_heading = False
        self._text = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.extend(value for name, value in attrs if name == "src" and value)
        elif re.fullmatch(r"h[1-6]", tag) and self.title is None:
            self._in_heading = True

    def handle_endtag(self, tag):
        if self._in_heading and re.fullmatch(r"h[1-6]", tag):
            self._in_heading = False
            self.title = " ".join("".join(self._text).split())

    def handle_data(self, data):
        if self._in_heading:
            self._text.append(data)


def read_markdown(path):
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, not a Markdown file")
    try:
        with open(path, encoding="utf-8") as stream:
            return stream.read()
    except FileNotFoundError as err:
        raise InputError(f"{path}: no such file") from err
    except OSError as err:
        raise InputError(f"{path}: cannot read ({err.strerror})") from err
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not UTF-8 text ({err.reason} at byte {err.start})") from err


def is_local(src):
    return not re.match(r"^([a-zA-Z][a-zA-Z0-9+.-]*:|//|#)", src)


def render(text, fallback_title):
    """(html page, image srcs) for Markdown text."""
    body = sanitize(make_converter().convert(text))
    collector = _Collector()
    collector.feed(body)
    collector.close()
    title = collector.title or fallback_title
    page = PAGE.format(title=html.escape(title, quote=False), style=STYLE.strip(), body=body)
    return page, collector.images


def build_parser():
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Render a Markdown report as one HTML page (tables, fenced code, "
                    "embedded style; relative images kept relative).")
    parser.add_argument("markdown", metavar="REPORT.md", help="the Markdown file")
    parser.add_argument("--out", metavar="REPORT.html",
                        help="the HTML to write (default: REPORT.md with .html, next to it)")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if markdown is None:
        print(f"{PROG}: Python-Markdown is missing (Debian: apt-get install python3-markdown)",
              file=sys.stderr)
        return 1
    out = args.out or os.path.splitext(args.markdown)[0] + ".html"
    if os.path.abspath(out) == os.path.abspath(args.markdown):
        print(f"{PROG}: {out}: the output would overwrite the Markdown", file=sys.stderr)
        return 2
    try:
        text = read_markdown(args.markdown)
        fallback = os.path.splitext(os.path.basename(args.markdown))[0]
        page, images = render(text, fallback)
        base = os.path.dirname(os.path.abspath(args.markdown))
        for src in images:
            if is_local(src) and not os.path.isfile(os.path.join(base, src)):
                print(f"{PROG}: warning: {args.markdown}: image {src} does not exist",
                      file=sys.stderr)
        try:
            with open(out, "w", encoding="utf-8") as stream:
                stream.write(page)
        except OSError as err:
            raise InputError(f"{out}: cannot write ({err.strerror})") from err
    except InputError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
