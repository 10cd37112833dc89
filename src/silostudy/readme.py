"""Generated blocks of a markdown file (the README's tables from the studies' outputs).

A block is the text between the lines `<!-- NAME:begin -->` and `<!-- NAME:end -->`;
`silostudy splice README.md --block NAME --from FILE` replaces it with FILE's text, so that a
table in the README is the one a study wrote (e.g. results/tradeoff/profiles.md), not a copy.
"""
from __future__ import annotations

import re
from pathlib import Path

from .io import write_text


def splice(text: str, block: str, content: str) -> str:
    """`text` with block `block` replaced by `content` (ValueError names a missing marker)."""
    begin, end = f"<!-- {block}:begin -->", f"<!-- {block}:end -->"
    pattern = re.compile(re.escape(begin) + r"\n.*?" + re.escape(end), re.S)
    if len(pattern.findall(text)) != 1:
        found = [m for m in (begin, end) if m not in text]
        raise ValueError(f"block '{block}': needs one '{begin}' line followed by one '{end}' "
                         f"line" + (f"; missing: {', '.join(found)}" if found else ""))
    body = content.rstrip("\n") + "\n"
    return pattern.sub(lambda _: f"{begin}\n{body}{end}", text)


def splice_file(path: str | Path, block: str, source: str | Path) -> None:
    """Splice `source`'s text into block `block` of the file at `path` (written atomically)."""
    path = Path(path)
    write_text(splice(path.read_text(), block, Path(source).read_text()), path)
