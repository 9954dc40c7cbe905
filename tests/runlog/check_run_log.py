#!/usr/bin/python3
"""Independent oracle for drivecal run logs (docs/run-log-format.md): opens one with h5py and
checks the documented layout on its own, then an expectation written by the C++ test.

    check_run_log.py RUN.h5 [--swmr] [--expect EXPECT.json] [--min-rows TABLE=N ...]

On its own: root format = "drivecal-run", format_version = 1, tool_version and start_time_utc
strings; the tables signals, control, events, blocks; every table a group with rate_hz; every
dataset one-dimensional, float64 with a string unit, or fixed-length strings; all datasets of a
table of one length (= rows if present); time non-decreasing.
EXPECT.json: {"attrs": {"/": {"name": value}, "/signals": {...}},
              "datasets": {"/signals/x": {"unit": "mm", "dtype": "float64", "rows": n,
                                           "chunked": true, "resizable": true,
                                           "values": {"812": 203.0}},
                           "/events/message": {"values": {"1": "text"}}}}
Exit status 0 and "OK" when everything matches.
"""
import json
import sys

import h5py
import numpy as np

errors = []


def check(condition, message):
    if not condition:
        errors.append(message)
    return condition


def text_of(value):
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def same(actual, expected):
    if isinstance(expected, str):
        return text_of(actual) == expected
    if isinstance(expected, float):
        return float(actual) == expected
    if isinstance(expected, int):
        return int(actual) == expected
    return actual == expected


def main(argv):
    path = argv[1]
    swmr = "--swmr" in argv
    expect = {}
    min_rows = {}
    for i, a in enumerate(argv):
        if a == "--expect":
            with open(argv[i + 1]) as f:
                expect = json.load(f)
        if a == "--min-rows":
            table, n = argv[i + 1].split("=")
            min_rows[table] = int(n)
    with h5py.File(path, "r", swmr=swmr) as f:
        check(text_of(f.attrs.get("format", b"")) == "drivecal-run", "/: format")
        check(int(f.attrs.get("format_version", -1)) == 1, "/: format_version")
        for name in ("tool_version", "start_time_utc"):
            check(name in f.attrs, "/: attribute " + name + " missing")
        for table in ("signals", "control", "events", "blocks"):
            check(table in f, "table /" + table + " missing")
        for table_name, table in f.items():
            if not check(isinstance(table, h5py.Group), "/" + table_name + ": not a group"):
                continue
            check("rate_hz" in table.attrs, "/" + table_name + ": rate_hz missing")
            lengths = set()
            for name, d in table.items():
                where = "/" + table_name + "/" + name
                if not check(isinstance(d, h5py.Dataset), where + ": not a dataset"):
                    continue
                check(d.ndim == 1, where + ": not one-dimensional")
                if d.dtype.kind == "f":
                    check(d.dtype == np.float64, where + ": dtype " + str(d.dtype))
                    check("unit" in d.attrs, where + ": unit missing")
                else:
                    check(d.dtype.kind == "S", where + ": dtype " + str(d.dtype))
                lengths.add(d.shape[0])
            if not check(len(lengths) == 1, "/" + table_name + ": lengths " + str(lengths)):
                continue
            n = lengths.pop()
            if "rows" in table.attrs:
                check(int(table.attrs["rows"]) == n, "/" + table_name + ": rows attribute")
            if table_name in min_rows:
                check(n >= min_rows[table_name],
                      "/%s: %d rows, expected at least %d" % (table_name, n, min_rows[table_name]))
            if "time" in table:
                t = table["time"][:]
                check(bool(np.all(np.diff(t) >= 0)), "/" + table_name + "/time: decreasing")
        for obj, attrs in expect.get("attrs", {}).items():
            for name, value in attrs.items():
                where = obj + "@" + name
                if check(name in f[obj].attrs, where + ": missing"):
                    check(same(f[obj].attrs[name], value),
                          "%s: %r, expected %r" % (where, text_of(f[obj].attrs[name]), value))
        for obj, spec in expect.get("datasets", {}).items():
            if not check(obj in f, obj + ": missing"):
                continue
            d = f[obj]
            if "unit" in spec:
                check(text_of(d.attrs.get("unit", b"")) == spec["unit"],
                      "%s: unit '%s', expected '%s'" % (obj, text_of(d.attrs.get("unit", b"")),
                                                        spec["unit"]))
            if "dtype" in spec:
                check(str(d.dtype) == spec["dtype"],
                      "%s: dtype %s, expected %s" % (obj, d.dtype, spec["dtype"]))
            if "rows" in spec:
                check(d.shape[0] == spec["rows"],
                      "%s: %d rows, expected %d" % (obj, d.shape[0], spec["rows"]))
            if spec.get("chunked"):
                check(d.chunks is not None, obj + ": not chunked")
            if spec.get("resizable"):
                check(d.maxshape == (None,), obj + ": maxshape " + str(d.maxshape))
            for row, value in spec.get("values", {}).items():
                actual = d[int(row)]
                check(same(actual, value),
                      "%s[%s]: %r, expected %r" % (obj, row, text_of(actual), value))
    if errors:
        for e in errors:
            print(e)
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
