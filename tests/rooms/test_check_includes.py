#!/usr/bin/env python3
"""check_includes.py refuses what crosses a room and accepts what does not (a tiny tree)."""
import pathlib
import subprocess
import sys
import tempfile

CHECKER = pathlib.Path(__file__).resolve().parent / "check_includes.py"
ROOMS = "common: \nstore: common\nsweep: store common\n"


def run(files):
    with tempfile.TemporaryDirectory() as d:
        root = pathlib.Path(d)
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text)
        (root / "stabilizer").mkdir(exist_ok=True)
        (root / "rooms.txt").write_text(ROOMS)
        r = subprocess.run([sys.executable, str(CHECKER), str(root), str(root / "rooms.txt")], capture_output=True, text=True)
        return r.returncode, r.stderr


def main():
    ok = {"runner/sweep/A.cpp": '#include "runner/store/B.h"\nconst char* help = "SQL, e.g. \\"SELECT kp\\"";\n',
          "runner/store/B.cpp": '#include <sqlite3.h>\nauto q = "SELECT id FROM runs";\n'}
    code, err = run(ok)
    assert code == 0, err
    for name, text, what in [
        ("runner/store/C.cpp", '#include "runner/sweep/A.h"\n', "runner/store/ may include only common"),
        ("runner/sweep/D.cpp", 'auto q = db.query("SELECT id FROM runs");\n', "an SQL statement outside runner/store/"),
        ("runner/sweep/E.cpp", "#include <sqlite3.h>\n", "only in runner/store/"),
        ("runner/other/F.cpp", "\n", "is no room"),
        ("stabilizer/G.h", '#include "runner/common/Json.h"\n', "stabilizer/ is pure math")]:
        code, err = run({**ok, name: text})
        assert code == 1 and what in err, (name, code, err)
    print("check_includes: OK")


if __name__ == "__main__":
    main()
