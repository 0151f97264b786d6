#!/usr/bin/env python3
"""Pastes the generated key and output tables into README.md in place of the old ones.

The tests ReadmeKeyTablesAreTheFieldLists and ReadmeTablesAreGeneratedFromTheLists compare them:
run this after adding or changing a key or an output field.
  python3 scripts/readme_tables.py [build/stairlab]
"""
import subprocess
import sys
from pathlib import Path


def replace_block(readme: str, block: str) -> str:
    """`block` in place of the old one: from the line that opens `block` through the last table
    row before a heading `block` does not have, or before prose."""
    lines = block.rstrip("\n").split("\n")
    start = readme.find(lines[0] + "\n")
    if start < 0:
        sys.exit(f"README.md: no line {lines[0]!r} to start the generated block at")
    heads = {l for l in lines if l.startswith("#")}
    end = offset = start
    for line in readme[start:].split("\n"):
        if (line.startswith("#") and line not in heads) or (line and line[0] not in "|#"):
            break
        offset += len(line) + 1
        if line.startswith("|"):
            end = offset
    return readme[:start] + block.rstrip("\n") + "\n" + readme[end:]


def main() -> None:
    binary = sys.argv[1] if len(sys.argv) > 1 else "build/stairlab"
    readme_path = Path(__file__).resolve().parent.parent / "README.md"
    readme = readme_path.read_text()
    for command in ("keys", "outputs"):
        block = subprocess.run([binary, command, "--markdown"], check=True, capture_output=True, text=True).stdout
        readme = replace_block(readme, block)
    readme_path.write_text(readme)


if __name__ == "__main__":
    main()
