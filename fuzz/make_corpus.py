#!/usr/bin/env python3
"""Writes the seed corpora and dictionaries of the fuzz targets (fuzz/run.sh) from the checkout.

  make_corpus.py SOURCE_DIR OUT_DIR

OUT_DIR/<target>/ gets the seeds, OUT_DIR/<target>.dict a libFuzzer dictionary: experiment and
scene files from experiments/ and assets/, the sweep words, URDFs and SQL statements the tests,
README and docs use, and small traces of both formats. Nothing here is committed; the resolved
configs are written by fuzz_resolved_config itself (STAIRLAB_FUZZ_SEEDS, fuzz/run.sh)."""
import hashlib
import pathlib
import re
import sys


def write(out, target, texts):
    folder = out / target
    folder.mkdir(parents=True, exist_ok=True)
    for text in texts:
        data = text.encode() if isinstance(text, str) else text
        (folder / hashlib.sha1(data).hexdigest()).write_bytes(data)


def write_dict(out, target, tokens):
    def quoted(token):
        return '"' + "".join(c if c.isprintable() and c not in '\\"' else f"\\x{ord(c):02X}" for c in token) + '"'
    lines = sorted({quoted(t) for t in tokens if t})
    (out / f"{target}.dict").write_text("\n".join(lines) + "\n")


def string_literals(text):
    # C++ string literals, raw ones included, without their escapes resolved beyond \" and \n.
    raw = [m.group(1) for m in re.finditer(r'R"\((.*?)\)"', text, re.S)]
    plain = [m.group(1).replace('\\"', '"').replace("\\n", "\n")
             for m in re.finditer(r'(?<!R)"((?:[^"\\\n]|\\.)*)"', text)]
    return raw, plain


def main(source, out):
    root = pathlib.Path(source)
    out = pathlib.Path(out)
    experiments = sorted((root / "experiments").glob("*.yaml"))
    scenes = sorted((root / "assets").rglob("*.yaml"))
    yaml_texts = [p.read_text() for p in experiments + scenes]
    keys = set(re.findall(r"^\| `([a-z0-9_.+]+)` \|", (root / "docs/keys.md").read_text(), re.M))
    sections = ["name", "robot", "scene", "gait", "stabilizer", "simulation", "sweep", "tune", "parameters",
                "mode", "samples", "replicates", "file", "low", "high", "log"]
    write(out, "fuzz_experiment_yaml", yaml_texts)
    write_dict(out, "fuzz_experiment_yaml", [k + ":" for k in keys | set(sections)] + ["&a", "*a", "<<:", "!!str", "[", "{"])

    tests = [p.read_text() for p in sorted((root / "tests").rglob("*.cpp"))]
    words = set()
    for text in tests:
        for literal in string_literals(text)[1]:
            if re.match(r"^[a-z_]+\.[a-z0-9_.+]+=[^\n]*$", literal):
                words.add(literal)
    sweeps = [p.read_text() for p in experiments if re.search(r"^sweep:", p.read_text(), re.M)]
    sorted_words = sorted(words)
    seeds = list(sweeps)
    for i, text in enumerate(sweeps):
        chunk = sorted_words[i * 4:(i + 1) * 4] or sorted_words[:4]
        seeds.append(text.rstrip("\n") + "\n--\n" + "\n".join(chunk) + "\n")
    write(out, "fuzz_sweep_spec", seeds)
    write_dict(out, "fuzz_sweep_spec", [k + ":" for k in keys | set(sections)] + [k + "=" for k in keys] +
               ["range(", "linspace(", "logspace(", "+", ",", "\n--\n", "grid", "zip", "random", "lhs"])

    urdfs = [(root / "assets/hrp4/hrp4.urdf").read_text()]
    for text in tests:
        urdfs += [lit for lit in string_literals(text)[0] if "<robot" in lit]
    write(out, "fuzz_urdf", urdfs)
    write_dict(out, "fuzz_urdf", ["<robot", "<link", "<joint", "<inertial", "<mass", "<inertia", "<origin", "<axis",
                                  "<limit", "<parent", "<child", "<collision", "<geometry", "<box", "<sphere",
                                  "<cylinder", "revolute", "continuous", "fixed", "floating", "prismatic", "name=",
                                  "type=", "link=", "xyz=", "rpy=", "value=", "size=", "radius=", "length=", "/>"])

    write(out, "fuzz_resolved_config", ['{"stairlab_resolved_config": 1, "name": "x", "config_json": "{}", "model_files": {}}\n'])
    write_dict(out, "fuzz_resolved_config", ['"' + k + '"' for k in keys] +
               ["stairlab_resolved_config", "config_json", "model_files", "robot.urdf", "robot.half_sitting"])

    traces = [
        "# stairlab trace format 2\ntime_s,phase,root_x_m,dcm_x_m,q_R_HIP_P\n0,double_support,0,0.01,-0.3\n"
        "0.005,double_support,0.001,0.011,-0.31\n0.01,right_single_support,0.002,0.012,-0.32\n",
        "time_s,phase,root_x,root_y,dcm_x\n0,ds,0,0,0\n0.005,ss,0.1,0.2,nan\n",
        "# stairlab trace format 3\ntime_s,phase\n0,ds\n",
    ]
    write(out, "fuzz_trace_table", traces)
    write_dict(out, "fuzz_trace_table", ["# stairlab trace format ", "phase", "time_s", "root_x_m", "nan", "inf", ",", "\n"])

    sql = set()
    for path in [root / "README.md", root / ".ci/run", *sorted((root / "docs").glob("*.md")), *sorted((root / "tests").rglob("*.cpp"))]:
        text = path.read_text()
        for literal in string_literals(text)[1] + re.findall(r'query \S+ "([^"]+)"', text):
            if re.match(r"^\s*(SELECT|WITH|PRAGMA|ATTACH|INSERT|UPDATE|DELETE|CREATE|DROP|VACUUM)\b", literal, re.I):
                sql.add(literal)
    write(out, "fuzz_sql_guard", sorted(sql))
    write_dict(out, "fuzz_sql_guard", ["SELECT", "FROM", "WHERE", "WITH", "RECURSIVE", "UNION", "JOIN", "PRAGMA",
                                       "ATTACH", "DETACH", "VACUUM INTO", "INSERT", "CREATE", "TEMP", "VIEW",
                                       "TRIGGER", "results", "runs", "experiments", "parameters", "metrics",
                                       "result_columns", "sqlite_master", "sqlite_schema", "config_json",
                                       "file_content", "pragma_table_info(", "load_extension(", "readfile(", "json_each(",
                                       "group_concat(", "printf(", "zeroblob(", "randomblob(", "CAST(", "AS", ";", "'", "\""])
    for target in sorted(p.name for p in out.iterdir() if p.is_dir()):
        print(f"{target}: {len(list((out / target).iterdir()))} seeds")


if __name__ == "__main__":
    main(*sys.argv[1:])
