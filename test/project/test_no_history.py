"""No history, host or tracker words in the prose of the code and the manual.

Docstrings, comments and Markdown prose say what the code does and why, in the present
tense. Past runs, the machine they ran on and the tracker belong in git history and
CHANGELOG.md; measurements with a host belong in bench/results/*.json and the table
generated from it. The scan reads Python's comments (``tokenize``) and docstrings (``ast``),
never its identifiers, and Markdown line by line outside fenced code blocks. Inline code in
backticks, URLs, doctest lines and generated blocks (between ``<!-- BEGIN`` and ``<!-- END``
markers, checked against their source by their own tests) are not prose and are skipped.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PY_TREES = ("drill_sim_ros", "test", "bench", "tools")
DOCS = ("docs",)
TOP_MARKDOWN = ("README.md",)
SKIP = {Path(__file__).resolve()}

# (label, pattern, reason). Patterns are case-insensitive and see prose only.
BANNED: tuple[tuple[str, str, str], ...] = (
    ("was", r"\bwas\b",
     "narrates a past state; say what the code does"),
    ("previously", r"\bpreviously\b",
     "compares with an older version of the code"),
    ("used to", r"(?<!\bis )(?<!\bare )(?<!\bbe )(?<!\bbeen )(?<!\bbeing )(?<!, )\bused to\b",
     "tells what the code did once ('is used to' is present tense and passes)"),
    ("no longer", r"\bno longer\b(?! than)",
     "tells what the code stopped doing ('no longer than 300 s' passes)"),
    ("anymore", r"\banymore\b",
     "tells what the code stopped doing"),
    ("tenant", r"\btenants?\b",
     "describes other load on one host, not the code"),
    ("slow spell", r"\bslow spells?\b",
     "describes one host's bad moment, not the code"),
    ("this machine", r"\bthis machine\b",
     "ties a figure to an unnamed host; name it in bench/results/*.json"),
    ("n-core host", r"\b(?:\d+|one|two|four|eight)-core\s+(?:host|machine|VM|box|laptop)\b",
     "ties a figure to one host; name it in bench/results/*.json"),
    ("this VM", r"\bthis VM\b",
     "ties a figure to an unnamed host; name it in bench/results/*.json"),
    ("development VM", r"\bdevelopment VM\b",
     "ties a figure to an unnamed host; name it in bench/results/*.json"),
    ("than before", r"\bthan before\b",
     "compares with an older version of the code"),
    ("before this change", r"\bbefore this change\b",
     "compares with an older version of the code"),
    ("now", r"(?<![.\w])now\b(?!\s*\()",
     "a time word that dates the text (`now` as code, in backticks or called, passes)"),
    ("percentage gained",
     r"(?:\b(?:another|a further|an extra|saves?d?|saving|cuts?|gains?e?d?|shaves?d?)\s+"
     r"(?:about\s+|roughly\s+|~\s?)?\d+(?:\.\d+)?\s?%)"
     r"|(?:\d+(?:\.\d+)?\s?%\s+(?:faster|slower|quicker|cheaper|fewer|less|more|better|worse)\b)",
     "a gain over an older version; the current figure goes in docs/performance.md"),
    ("x faster than",
     r"\d[\d,.]*\s?[x×]\s+(?:faster|slower|quicker)\s+than\b"
     r"(?!\s+(?:real[ -]time|wall[ -]clock))"
     r"|\b(?:faster|slower|quicker)\s+than\s+(?:before|main|it was|last time"
     r"|the (?:previous|old|last|earlier|original)\b)",
     "a gain over an older version ('34,670x faster than real time' is a speed and passes)"),
    ("date", r"\b20\d\d-\d\d-\d\d\b",
     "dates a run or an edit; git history has the date"),
    ("tracker number", r"\b(?:issues?|pull requests?|PR)\s+#?\d+\b|(?<![\w&#/])#\d{1,5}\b",
     "points into the tracker; the code and the docs say the thing itself"),
    ("commit hash", r"\(\s*(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}\s*\)"
     r"|\bcommit\s+(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}\b",
     "points at an old commit; say what the code does"),
    ("load average", r"\bload averages?\b\W{0,3}(?:(?:of|at|was|is|around|about|near)\s+)?~?\d",
     "a run's load is a measurement with a host; it belongs in bench/results/*.json"),
)
COMPILED = [(label, re.compile(pattern, re.IGNORECASE), reason)
            for label, pattern, reason in BANNED]

URL = re.compile(r"\b(?:https?|file)://\S+")
INLINE_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1")
DOCTEST = re.compile(r"^\s*(?:>>>|\.\.\.)(?:\s|$)")
FENCE = re.compile(r"^\s*(```|~~~)")
GENERATED_BEGIN = re.compile(r"<!--\s*BEGIN\b")
GENERATED_END = re.compile(r"<!--\s*END\b")
ESCAPE = re.compile(r"\\[ntr]")


def prose(line: str) -> str:
    """``line`` without what is code or an address: inline code, URLs, doctest lines."""
    if DOCTEST.match(line):
        return ""
    return URL.sub(" ", INLINE_CODE.sub(" ", line))


def hits(text: str):
    """(label, reason) of every banned pattern in one line of prose."""
    line = prose(text)
    for label, regex, reason in COMPILED:
        if regex.search(line):
            yield label, reason


def python_prose(path: Path):
    """(line number, text) of the comments and docstrings of a Python file.

    A docstring here is any string literal that stands as a statement of its own (module,
    class and function docstrings, attribute docstrings). Messages the code prints or raises
    are its output, not its documentation, and are not read.
    """
    source = path.read_text(encoding="utf-8")
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            yield tok.start[0], tok.string
    lines = source.splitlines()
    for node in ast.walk(ast.parse(source, filename=str(path))):
        if (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
                and isinstance(node.value.value, str)):
            for number in range(node.lineno, node.end_lineno + 1):
                yield number, ESCAPE.sub(" ", lines[number - 1])


def markdown_prose(path: Path):
    """(line number, text) of the Markdown lines outside fenced code and generated blocks."""
    fence = None
    generated = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        marker = FENCE.match(line)
        if fence:
            if marker and marker[1] == fence:
                fence = None
            continue
        if marker:
            fence = marker[1]
            continue
        if generated:
            generated = not GENERATED_END.search(line)
            continue
        if GENERATED_BEGIN.search(line):
            generated = not GENERATED_END.search(line)
            continue
        yield number, line


def scanned_files():
    """The Python and Markdown files the scan reads, CHANGELOG.md and this file left out."""
    for tree in PY_TREES:
        for path in sorted((ROOT / tree).rglob("*")):
            if path.suffix in (".py", ".md") and path.resolve() not in SKIP:
                yield path
    for tree in DOCS:
        yield from sorted((ROOT / tree).rglob("*.md"))
    for name in TOP_MARKDOWN:
        if (ROOT / name).is_file():
            yield ROOT / name


def findings() -> list[str]:
    """``file:line: label (reason)`` for every banned word in the scanned prose."""
    found = []
    for path in scanned_files():
        if any(part in (".venv", "build", "install", "log") for part in path.parts):
            continue
        lines = python_prose(path) if path.suffix == ".py" else markdown_prose(path)
        for number, text in sorted(lines):
            for label, reason in hits(text):
                found.append(f"{path.relative_to(ROOT)}:{number}: {label!r} ({reason})")
    return found


def test_no_history_machine_or_tracker_words():
    found = findings()
    assert not found, f"{len(found)} history words in prose:\n" + "\n".join(found)


def test_present_tense_text_passes():
    for text in ("Integrate before the step; RigModel.run returns the trace.",
                 "The buffer is used to hold one step; a timeout no longer than 300 s.",
                 "`now` is the clock; the rig calls self.get_clock().now() each tick.",
                 "The colour #1f77b4 and the page https://example.org/issues/12#3 are code.",
                 "The rig runs 34,670x faster than real time on the host in the table.",
                 "Axial waves travel about 1.6 times faster than torsional ones.",
                 "The host record holds the CPU model, cores, Python and load average at start.",
                 "Equation (12) of the paper; 15 % of the weight on bit."):
        assert not list(hits(text)), text


def test_history_text_is_caught():
    for text, label in (("That was most of the cost.", "was"),
                        ("It now publishes the clock.", "now"),
                        ("Inlining saved another ~15 % of the step.", "percentage gained"),
                        ("The kernel is 15 % faster.", "percentage gained"),
                        ("It runs 2x faster than main.", "x faster than"),
                        ("The kernel runs faster than before.", "than before"),
                        ("Measured 2026-12-17 on the VM.", "date"),
                        ("See issue 10 and #11.", "tracker number"),
                        ("Against the previous main (d2ba5f3).", "commit hash"),
                        ("Slower on this machine with another tenant.", "this machine"),
                        ("It compiles in 20 s on a 2-core host.", "n-core host"),
                        ("The load average was 3.2 during the run.", "load average"),
                        ("The load average of 2.5 slowed it.", "load average")):
        assert label in {found for found, _ in hits(text)}, text
