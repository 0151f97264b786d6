#!/usr/bin/env python3
"""Refuses an #include that crosses the rooms of runner/ against their layering.

  check_includes.py SOURCE_DIR ROOMS_TXT

ROOMS_TXT (written by CMake from its stairlab_room() calls) has one line per room,
"room: below1;below2;...", the rooms it may include. Also: the engines' headers only in sim/,
SQLite and every SQL statement (a string literal opening with SELECT, INSERT, UPDATE, DELETE,
CREATE, DROP, ALTER, WITH, PRAGMA or ATTACH) only in store/, NLopt only in tune/, CLI11 only in
cli/, and nothing of runner/ or of an engine, SQLite or YAML in stabilizer/. Prints one line per violation and exits 1 on any."""
import pathlib
import re
import sys

# (header prefix, the only rooms that may include it)
EXTERNAL = [("btBulletDynamicsCommon", {"sim"}), ("BulletDynamics/", {"sim"}), ("LinearMath/", {"sim"}),
            ("mujoco/", {"sim"}), ("sqlite3.h", {"store"}), ("nlopt", {"tune"}), ("CLI/", {"cli"})]
STABILIZER_FORBIDDEN = ("runner/", "btBulletDynamicsCommon", "BulletDynamics/", "LinearMath/", "mujoco/",
                        "sqlite3.h", "yaml-cpp/")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
SQL = re.compile(r'(?<![\\\w])"\s*(SELECT|INSERT|UPDATE|DELETE|CREATE|DROP|ALTER|WITH|PRAGMA|ATTACH)\s')


def main(source, rooms_txt):
    allowed = {}
    for line in pathlib.Path(rooms_txt).read_text().splitlines():
        if line.strip():
            room, _, below = line.partition(":")
            allowed[room.strip()] = {b for b in re.split(r"[;\s]+", below) if b}
    root = pathlib.Path(source)
    bad = []
    for path in sorted((root / "runner").glob("*/*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        room = path.parent.name
        if room not in allowed:
            bad.append(f"{path.relative_to(root)}: folder runner/{room}/ is no room of CMakeLists.txt")
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if room != "store" and SQL.search(line):
                bad.append(f"{path.relative_to(root)}:{n}: an SQL statement outside runner/store/ (add a query there)")
            m = INCLUDE.match(line)
            if not m:
                continue
            header = m.group(1)
            other = re.match(r"runner/(\w+)/", header)
            if other and other.group(1) != room and other.group(1) not in allowed[room]:
                bad.append(f"{path.relative_to(root)}:{n}: {header}: runner/{room}/ may include only "
                           f"{', '.join(sorted(allowed[room])) or 'nothing of runner/'}")
            for prefix, rooms in EXTERNAL:
                if header.startswith(prefix) and room not in rooms:
                    bad.append(f"{path.relative_to(root)}:{n}: {header}: only in runner/{'/, runner/'.join(sorted(rooms))}/")
    for path in sorted((root / "stabilizer").glob("*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if m and m.group(1).startswith(STABILIZER_FORBIDDEN):
                bad.append(f"{path.relative_to(root)}:{n}: {m.group(1)}: stabilizer/ is pure math (no runner/, engine, SQLite or YAML)")
    for line in bad:
        print(f"rooms: {line}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: check_includes.py SOURCE_DIR ROOMS_TXT")
    sys.exit(main(sys.argv[1], sys.argv[2]))
