"""The versions of the trace CSV (`stairlab run --trace`) and the one Python list of the columns
renamed between them: every Python reader of traces (runner/plot/plot_traces.py,
scripts/phenomena_trace.py and, through it, scripts/findings*.py) reads old traces too.
(C++'s list is runner/common/TraceFormat.h; tests/integration/test_output_fields.cpp checks that the two agree.)

  format 1 (until issue 19): no first line; 24 columns without a unit suffix (dcm_x, root_roll).
  format 2: a first line "# stairlab trace format 2", then the header; every scalar column carries
            its unit (dcm_x_m, root_roll_rad); the per-joint families keep tau_<JOINT>, q_<JOINT>.
"""

FORMAT = 2
FORMAT_PREFIX = "# stairlab trace format "
FORMAT_LINE = FORMAT_PREFIX + str(FORMAT)

# Format 1's names of the columns format 2 renamed: old -> new.
RENAMED_IN_FORMAT_2 = {
    "dcm_ref_x": "dcm_ref_x_m", "dcm_ref_y": "dcm_ref_y_m", "dcm_x": "dcm_x_m", "dcm_y": "dcm_y_m",
    "zmp_ref_x": "zmp_ref_x_m", "zmp_ref_y": "zmp_ref_y_m", "zmp_cmd_x": "zmp_cmd_x_m", "zmp_cmd_y": "zmp_cmd_y_m",
    "zmp_qp_x": "zmp_qp_x_m", "zmp_qp_y": "zmp_qp_y_m", "zmp_x": "zmp_x_m", "zmp_y": "zmp_y_m",
    "com_ref_x": "com_ref_x_m", "com_ref_y": "com_ref_y_m", "com_ref_z": "com_ref_z_m",
    "com_x": "com_x_m", "com_y": "com_y_m", "com_z": "com_z_m",
    "root_x": "root_x_m", "root_y": "root_y_m", "root_z": "root_z_m",
    "root_roll": "root_roll_rad", "root_pitch": "root_pitch_rad", "root_yaw": "root_yaw_rad",
}


class TraceFormatError(ValueError):
    """A first line that names a format this reader does not know."""


def format_of(first_line):
    """The format a trace's first line (without its line end) declares: 1 for a line that is no
    format line (a format-1 header), else its number; TraceFormatError for an unknown one."""
    if not first_line.startswith(FORMAT_PREFIX):
        return 1
    number = first_line[len(FORMAT_PREFIX):].strip()
    if not number.isdigit() or not 1 <= int(number) <= FORMAT:
        raise TraceFormatError(f"'{first_line}': expected trace format 1 to {FORMAT} (a trace of a newer stairlab?)")
    return int(number)


def current_name(name, fmt):
    """The current name of column `name` of a trace of format `fmt`."""
    return RENAMED_IN_FORMAT_2.get(name, name) if fmt < 2 else name


def read_header(reader):
    """Reads the format line (if any) and the header from `reader` (a csv.reader of a trace) and
    returns (format, header) with the header's names current, `reader` left at the first data row;
    header None for a file without one. Raises TraceFormatError for an unknown format."""
    first = next(reader, None)
    if first is None:
        return 1, None
    fmt = format_of(",".join(first).strip())
    header = next(reader, None) if fmt > 1 else first
    if header is None:
        return fmt, None
    return fmt, [current_name(h.strip(), fmt) for h in header]
