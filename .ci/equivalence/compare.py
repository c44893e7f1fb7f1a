#!/usr/bin/env python3
"""Compare two output trees of produce.sh to the last bit, apart from documented renames.

Usage: compare.py OLD_DIR NEW_DIR

JSON and JSON lines are compared value by value (floats as parsed doubles, i.e. bit for bit),
after renaming the old tree's keys by RENAMES and dropping timing fields; a key only the new
tree has is allowed when ADDED_KEYS lists it, and items the new tree appends to the arrays
under a key of ADDED_TUPLE_ITEMS are passed over. CSV files are compared
cell by cell after renaming header cells. SVG charts are compared with the text of <text>
elements removed (titles and legends may be renamed; every drawn path and point must be equal).
HTML report pages are compared without their timings section and host-fact rows.
.npy files are compared byte for byte. File names are mapped through FILE_RENAMES.
Exit 0 when equal, 1 with a list of differences otherwise.

Round-off mode: compare.py OLD_DIR NEW_DIR --relative R [--absolute A]
accepts a number that moved by at most R * max(|old|, |new|) + A (JSON and CSV numbers, the
numbers printed in SVG and HTML, with one unit of their last printed digit on top, and .npy
arrays, relative to each array's largest entry), for changes that reorder floating-point
operations. Everything else (keys, strings, integers, labels, file sets) must still be equal.
It prints, per JSON key or CSV column, the largest absolute and relative change found.
"""
import base64
import csv
import json
import os
import re
import struct
import sys

# Old key -> new key, applied to every JSON object key and CSV header cell of the old tree.
# Extend this table with every rename made; nothing else may differ.
RENAMES = {
    "flap_coning_deg": "coning_deg",
}
# Old key -> new key inside objects keyed by grid axis only (a record's "coords", a boundary's
# "line"): the sweep's speed axis V/(Omega R) was called advance_ratio (which stays a key
# elsewhere: mu in point JSON and the trim extras).
COORD_RENAMES = {
    "advance_ratio": "speed_ratio",
}
AXIS_KEYED = {"coords", "line"}
# Old string value -> new string value, applied to every JSON string value of the old tree
# (axis names in grids and chart lists, the grid's speed unit).
VALUE_RENAMES = {
    "advance_ratio": "speed_ratio",
}
# Old CSV header cell -> new, for the tidy tables (the axis columns of modes.csv).
HEADER_RENAMES = {
    "advance_ratio": "speed_ratio",
}
# Keys the new tree may add to an object of the old (fields that records gained), each with the
# change that added it. Only an added key is passed over; where both trees have it, it is
# compared like any other.
ADDED_KEYS = {
    # A mode's physical family, stored from the coordinates' typed identities (issue 14: no
    # reading the label's text to learn what a mode is).
    "family",
    # Issue 27: the A(psi) sample count chosen by accuracy and its change (a point's floquet
    # summary), and the flag of a real multiplier that may be a split complex pair (written
    # only when true).
    "azimuth_samples",
    "sample_change_per_s",
    "split_complex_pair",
    # Issue 26: sweep.json names the points format (2: vectors as base64; its absence is 1).
    "points_format",
}
# Keys whose values are lists of fixed-length arrays to which the new tree may have appended
# items (fields that records gained), with the old length and the change that added them. An
# old entry of that length is compared with the new entry's first items; an entry of any other
# length is compared whole.
ADDED_TUPLE_ITEMS = {
    # A participation group's kind, stored from the coordinates' typed identities: [name,
    # share] became [name, share, kind] (issue 14: no reading group names to learn what a
    # group is).
    "participation_groups": 2,
}
# Keys whose values are timings or host facts, never compared.
IGNORED_KEYS = {"timings_s", "timings", "wall_s", "worker_busy_s", "parallel_utilization",
                "elapsed_s", "crate_version", "sweep_hash", "threads"}
# (regex, replacement) applied to the old tree's relative file paths.
FILE_RENAMES = [
    (r"advance_ratio", "speed_ratio"),
]


if os.environ.get("EQUIVALENCE_NO_RENAMES"):
    # Comparing a build with itself (a check of this script): no renames.
    RENAMES, COORD_RENAMES, VALUE_RENAMES, HEADER_RENAMES, FILE_RENAMES = {}, {}, {}, {}, []
    ADDED_KEYS = set()
    ADDED_TUPLE_ITEMS = {}


def rename_path(rel):
    for pattern, replacement in FILE_RENAMES:
        rel = re.sub(pattern, replacement, rel)
    return rel


def rename(value, table=None):
    if isinstance(value, dict):
        keys = table if table is not None else RENAMES
        return {keys.get(k, k): rename(v, COORD_RENAMES if k in AXIS_KEYED else None)
                for k, v in value.items() if k not in IGNORED_KEYS}
    if isinstance(value, list):
        return [rename(v) for v in value]
    if isinstance(value, str):
        return VALUE_RENAMES.get(value, value)
    return value


def strip_ignored(value):
    if isinstance(value, dict):
        return {k: strip_ignored(v) for k, v in value.items() if k not in IGNORED_KEYS}
    if isinstance(value, list):
        return [strip_ignored(v) for v in value]
    return value


def diff(a, b, path, out):
    if len(out) > 20:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a and k in ADDED_KEYS:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'new' if k in b else 'old'}")
            elif k in ADDED_TUPLE_ITEMS and isinstance(a[k], list) and isinstance(b[k], list):
                n = ADDED_TUPLE_ITEMS[k]
                new = [y[:n] if isinstance(x, list) and isinstance(y, list) and len(x) == n
                       else y for x, y in zip(a[k], b[k])] + b[k][len(a[k]):]
                diff(a[k], new, f"{path}/{k}", out)
            else:
                diff(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif TOLERANCE is not None and is_number(a) and is_number(b) and not (
            isinstance(a, int) and isinstance(b, int)):
        record_change(path, a, b, out)
    elif type(a) is not type(b) or a != b:
        out.append(f"{path}: {a!r} vs {b!r}")


# Round-off mode (--relative R [--absolute A]): (R, A), or None for bit-for-bit.
TOLERANCE = None
# Per key (last path component, indices dropped): [largest |change|, largest relative change,
# the (old, new) pair of that relative change, values compared].
CHANGES = {}
LEAF = re.compile(r"([^/\[\]]+)(?:\[\d+\])*$")


def is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def within(a, b, slack=0.0):
    relative, absolute = TOLERANCE
    return abs(a - b) <= relative * max(abs(a), abs(b)) + absolute + slack


def record_change(path, a, b, out):
    a, b = float(a), float(b)
    if a == b or (a != a and b != b):
        change, rel = 0.0, 0.0
    else:
        change = abs(a - b)
        rel = change / max(abs(a), abs(b))
    m = LEAF.search(path)
    key = m.group(1) if m else path
    entry = CHANGES.setdefault(key, [0.0, 0.0, None, 0])
    entry[3] += 1
    entry[0] = max(entry[0], change)
    if rel > entry[1]:
        entry[1], entry[2] = rel, (a, b)
    if not within(a, b):
        out.append(f"{path}: {a!r} vs {b!r} (beyond the tolerance)")


NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def numbers_within(old_text, new_text):
    """Texts equal apart from numbers within the tolerance (plus one unit of the last printed
    digit, for rounding); returns (ok, largest relative change)."""
    old_parts, new_parts = NUMBER.split(old_text), NUMBER.split(new_text)
    if old_parts != new_parts:
        return False, None
    largest = 0.0
    for x, y in zip(NUMBER.findall(old_text), NUMBER.findall(new_text)):
        if x == y:
            continue
        a, b = float(x), float(y)
        digits = len(x.split(".")[1].split("e")[0].split("E")[0]) if "." in x else 0
        if not within(a, b, 10.0 ** -digits):
            return False, None
        largest = max(largest, abs(a - b) / max(abs(a), abs(b)))
    return True, largest


def npy_within(old, new):
    import numpy as np
    a, b = np.load(old), np.load(new)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False, None
    scale = float(np.abs(a).max()) if a.size else 0.0
    change = float(np.abs(a - b).max()) if a.size else 0.0
    relative, absolute = TOLERANCE
    return change <= relative * scale + absolute, (change / scale if scale else change)


def expand_vectors(record):
    """A points.jsonl record of points format 2 (a mode's `shape` and the trim's `warm_start`
    as base64 text of little-endian doubles) in the array form of format 1; a format-1 record
    is returned as it is. The doubles are the same bits either way."""
    outcome = record.get("outcome") if isinstance(record, dict) else None
    if not isinstance(outcome, dict):
        return record

    def doubles(text):
        raw = base64.b64decode(text, validate=True)
        return list(struct.unpack(f"<{len(raw) // 8}d", raw))

    if isinstance(outcome.get("warm_start"), str):
        outcome["warm_start"] = doubles(outcome["warm_start"])
    for mode in outcome.get("modes") or []:
        if isinstance(mode, dict) and isinstance(mode.get("shape"), str):
            xs = doubles(mode["shape"])
            mode["shape"] = [[xs[i], xs[i + 1]] for i in range(0, len(xs), 2)]
    return record


def load_json(path):
    with open(path) as f:
        if path.endswith(".jsonl"):
            records = [expand_vectors(json.loads(line)) for line in f if line.strip()]
            # Points are appended in completion order; compare them by (case, index).
            return {json.dumps([r.get("case"), r.get("index")]): r for r in records}
        return json.load(f)


def load_csv(path, renamed):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if rows and renamed:
        rows[0] = [HEADER_RENAMES.get(c, RENAMES.get(c, c)) for c in rows[0]]
    return rows


def csv_records(rows):
    """Rows as {header: cell} with numeric cells as floats (round-off mode)."""
    def cell(text):
        try:
            return float(text)
        except ValueError:
            return text
    if not rows:
        return rows
    return [rows[0]] + [{h: cell(c) for h, c in zip(rows[0], row)} for row in rows[1:]]


TEXT = re.compile(r"(<text[^>]*>)(.*?)(</text>)", re.S)


TIMINGS_SECTION = re.compile(r'<h2 id="timings">.*?</table>', re.S)
TABLE_ROW = re.compile(r"<tr><td>([^<]*)</td><td>[^<]*</td></tr>")


def load_html(path):
    """The sweep report page without what the JSON comparison ignores: its timings section and
    the rows of host facts (wall time, parallel utilization: IGNORED_KEYS with spaces)."""
    with open(path) as f:
        text = TIMINGS_SECTION.sub("", f.read())
    return TABLE_ROW.sub(
        lambda m: "" if m.group(1).replace(" ", "_") in IGNORED_KEYS else m.group(0), text)


def load_svg(path):
    with open(path) as f:
        return TEXT.sub(r"\1\3", f.read())


def main():
    global TOLERANCE
    args = sys.argv[1:]
    if "--relative" in args:
        i = args.index("--relative")
        relative = float(args[i + 1])
        del args[i:i + 2]
        absolute = 0.0
        if "--absolute" in args:
            j = args.index("--absolute")
            absolute = float(args[j + 1])
            del args[j:j + 2]
        TOLERANCE = (relative, absolute)
    old_root, new_root = args[0], args[1]
    text_changes = {}
    old_files = {}
    for d, _, files in os.walk(old_root):
        for name in files:
            rel = os.path.relpath(os.path.join(d, name), old_root)
            old_files[rename_path(rel)] = rel
    new_files = set()
    for d, _, files in os.walk(new_root):
        for name in files:
            new_files.add(os.path.relpath(os.path.join(d, name), new_root))
    problems = []
    for rel in sorted(set(old_files) ^ new_files):
        if rel.endswith(".log"):
            continue
        problems.append(f"{rel}: only in {'new' if rel in new_files else 'old'}")
    compared = 0
    for rel in sorted(set(old_files) & new_files):
        old, new = os.path.join(old_root, old_files[rel]), os.path.join(new_root, rel)
        out = []
        if rel.endswith(".log"):
            continue
        if rel.endswith(".json") or rel.endswith(".jsonl"):
            diff(rename(load_json(old)), strip_ignored(load_json(new)), "", out)
        elif rel.endswith(".csv"):
            old_rows, new_rows = load_csv(old, True), load_csv(new, False)
            if TOLERANCE is not None:
                old_rows, new_rows = csv_records(old_rows), csv_records(new_rows)
            diff(old_rows, new_rows, "", out)
        elif rel.endswith(".html") or rel.endswith(".svg"):
            loader = load_html if rel.endswith(".html") else load_svg
            old_text, new_text = loader(old), loader(new)
            if old_text != new_text:
                ok, largest = (numbers_within(old_text, new_text) if TOLERANCE is not None
                               else (False, None))
                if ok:
                    kind = os.path.splitext(rel)[1]
                    text_changes[kind] = max(text_changes.get(kind, 0.0), largest)
                else:
                    out.append("page differs (timings and host facts aside)"
                               if rel.endswith(".html") else "drawing differs")
        elif rel.endswith(".npy") and TOLERANCE is not None:
            ok, largest = npy_within(old, new)
            if ok:
                text_changes[".npy"] = max(text_changes.get(".npy", 0.0), largest)
            else:
                out.append("array differs beyond the tolerance")
        else:
            with open(old, "rb") as f, open(new, "rb") as g:
                if f.read() != g.read():
                    out.append("bytes differ")
        compared += 1
        problems.extend(f"{rel}: {p}" for p in out)
    for p in problems:
        print(p)
    if TOLERANCE is not None:
        print(f"round-off mode: relative {TOLERANCE[0]:g}, absolute {TOLERANCE[1]:g}")
        print(f"{'key':32s} {'values':>8s} {'max |change|':>13s} {'max relative':>13s}  (old, new)")
        for key, (change, rel, pair, count) in sorted(CHANGES.items()):
            print(f"{key:32s} {count:8d} {change:13.3e} {rel:13.3e}  {pair if pair else ''}")
        for kind, largest in sorted(text_changes.items()):
            print(f"{kind} files: numbers moved by at most {largest:.3e} (relative)")
    print(f"{compared} files compared, {len(problems)} differences")
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
