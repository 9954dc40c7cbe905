#!/usr/bin/python3
"""Independent oracle for drivecal process files (docs/process-format.md): opens one with h5py
and checks it against an expectation written by the C++ test (h5py_oracle_test.cpp).

    check_process.py EXPECT.json

EXPECT.json:
  {"path": "...",
   "attrs": {"/": {"format": "drivecal-process", "format_version": 1, ...},
             "/tool": {"flutes": 3, "diameter_m": 0.012, ...}, ...},
   "vector_attrs": {"/stock": {"min_m": [x, y, z]}},
   "program": {"text": "...", "name": "..."},
   "datasets": {"/states/mean_force_N": {"unit": "N", "dtype": "float64", "shape": [n, 3],
                                         "chunked": true, "compressed": true,
                                         "values": {"7": [fx, fy, fz]}}}}
Also checks on its own: the program's sha256 attribute is the SHA-256 of its text (hashlib),
every dataset of /states and /blocks has a unit and a description, all /states columns have the
same number of rows, t_nominal_s lies on the state grid, and /blocks first_state/state_count
partition /states by block_index. Exit status 0 and "OK" when everything matches.
"""
import hashlib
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
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def check_attr(obj, name, expected, where):
    if not check(name in obj.attrs, f"{where}: attribute {name} missing"):
        return
    value = obj.attrs[name]
    if isinstance(expected, str):
        check(isinstance(value, bytes), f"{where}: {name} is {type(value).__name__}, expected a "
              "fixed-length string (bytes)")
        check(text_of(value) == expected, f"{where}: {name} = {text_of(value)!r}, expected "
              f"{expected!r}")
    elif isinstance(expected, bool) or isinstance(expected, int):
        check(isinstance(value, np.integer), f"{where}: {name} is {type(value).__name__}, "
              "expected an integer")
        check(int(value) == int(expected), f"{where}: {name} = {value}, expected {expected}")
    else:
        check(isinstance(value, np.floating) and value.dtype == np.float64,
              f"{where}: {name} is {type(value).__name__}, expected float64")
        check(float(value) == float(expected), f"{where}: {name} = {value!r}, expected "
              f"{expected!r}")


def check_dataset(h5, path, expect):
    if not check(path in h5, f"{path}: missing"):
        return
    d = h5[path]
    if "unit" in expect:
        check(text_of(d.attrs.get("unit", b"")) == expect["unit"],
              f"{path}: unit {text_of(d.attrs.get('unit', b''))!r}, expected {expect['unit']!r}")
    if "dtype" in expect:
        check(str(d.dtype) == expect["dtype"], f"{path}: dtype {d.dtype}, expected "
              f"{expect['dtype']}")
    if "shape" in expect:
        check(list(d.shape) == expect["shape"], f"{path}: shape {d.shape}, expected "
              f"{expect['shape']}")
    if expect.get("chunked"):
        check(d.chunks is not None, f"{path}: not chunked")
    if expect.get("compressed"):
        check(d.compression == "gzip", f"{path}: compression {d.compression}, expected gzip")
    for row, value in expect.get("values", {}).items():
        actual = d[int(row)]
        check(np.array_equal(np.asarray(actual), np.asarray(value)),
              f"{path}[{row}] = {actual!r}, expected {value!r}")


def self_checks(h5):
    program = h5["program"]
    text = program[()]
    text = text if isinstance(text, bytes) else str(text).encode("utf-8")
    check(hashlib.sha256(text).hexdigest() == text_of(program.attrs["sha256"]),
          "/program: sha256 attribute is not the SHA-256 of the text")
    rows = None
    for table in ("states", "blocks"):
        for name, d in h5[table].items():
            where = f"/{table}/{name}"
            check("unit" in d.attrs, f"{where}: unit attribute missing")
            check("description" in d.attrs, f"{where}: description attribute missing")
            if table == "states":
                rows = d.shape[0] if rows is None else rows
                check(d.shape[0] == rows, f"{where}: {d.shape[0]} rows, expected {rows}")
    period = float(h5["simulation"].attrs["state_period_s"])
    t = h5["states/t_nominal_s"][:]
    check(np.all(np.abs(t - period * np.arange(t.size)) <= 1e-3 * period),
          "/states/t_nominal_s: off the grid k * state_period_s")
    index = h5["states/block_index"][:]
    first = h5["blocks/first_state"][:]
    count = h5["blocks/state_count"][:]
    for k in range(first.size):
        members = np.nonzero(index == k)[0]
        check(count[k] == members.size, f"/blocks/state_count[{k}] = {count[k]}, states say "
              f"{members.size}")
        if members.size:
            check(first[k] == members[0], f"/blocks/first_state[{k}] = {first[k]}, states say "
                  f"{members[0]}")


def main():
    with open(sys.argv[1]) as f:
        expect = json.load(f)
    with h5py.File(expect["path"], "r") as h5:
        for where, attrs in expect.get("attrs", {}).items():
            obj = h5[where]
            for name, value in attrs.items():
                check_attr(obj, name, value, where)
        for where, attrs in expect.get("vector_attrs", {}).items():
            for name, value in attrs.items():
                actual = h5[where].attrs.get(name)
                check(actual is not None and np.array_equal(actual, np.asarray(value)),
                      f"{where}: {name} = {actual!r}, expected {value!r}")
        if "program" in expect:
            program = h5["program"]
            check(text_of(program[()]) == expect["program"]["text"], "/program: text differs")
            check_attr(program, "name", expect["program"]["name"], "/program")
        for path, d in expect.get("datasets", {}).items():
            check_dataset(h5, path, d)
        self_checks(h5)
    if errors:
        for e in errors:
            print(e)
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
