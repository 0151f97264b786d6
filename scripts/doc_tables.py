#!/usr/bin/env python3
"""Pastes the generated key and output tables into docs/keys.md and docs/outputs.md in place of
the old ones.

The tests DocKeyTablesAreTheFieldLists and DocTablesAreGeneratedFromTheLists compare them: run
this after adding or changing a key or an output field.
  python3 scripts/doc_tables.py [build/stairlab]
"""
import subprocess
import sys
from pathlib import Path


def replace_block(doc: str, block: str, name: str) -> str:
    """`block` in place of the old one: from the line that opens `block` through the last table
    row before a heading `block` does not have, or before prose."""
    lines = block.rstrip("\n").split("\n")
    start = doc.find(lines[0] + "\n")
    if start < 0:
        sys.exit(f"{name}: no line {lines[0]!r} to start the generated block at")
    heads = {l for l in lines if l.startswith("#")}
    end = offset = start
    for line in doc[start:].split("\n"):
        if (line.startswith("#") and line not in heads) or (line and line[0] not in "|#"):
            break
        offset += len(line) + 1
        if line.startswith("|"):
            end = offset
    return doc[:start] + block.rstrip("\n") + "\n" + doc[end:]


def main() -> None:
    binary = sys.argv[1] if len(sys.argv) > 1 else "build/stairlab"
    docs = Path(__file__).resolve().parent.parent / "docs"
    for command in ("keys", "outputs"):
        path = docs / f"{command}.md"
        block = subprocess.run([binary, command, "--markdown"], check=True, capture_output=True, text=True).stdout
        path.write_text(replace_block(path.read_text(), block, f"docs/{command}.md"))


if __name__ == "__main__":
    main()
