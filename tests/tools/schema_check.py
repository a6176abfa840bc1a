#!/usr/bin/python3
"""Validates volbake JSON reports against tests/schema/*.schema.json (issue 11).

usage: schema_check.py SCHEMA_DIR REPORT.json...
Each report is picked its schema by its "schema" field ("volbake.bake/1" ->
bake.schema.json); a .raw output's .json is checked through its "report" object.
Prints one line a failure naming the file and the field; exit 1 if any failed, or
if a schema file was never used (a report kind the test no longer produces)."""
import json
import os
import sys

import jsonschema


def main():
    sdir, files = sys.argv[1], sys.argv[2:]
    store, used = {}, {}
    for name in sorted(os.listdir(sdir)):
        if name.endswith(".schema.json"):
            with open(os.path.join(sdir, name)) as f:
                s = json.load(f)
            store[s["$id"]] = s
            used[s["properties"]["schema"]["const"]] = 0
    bad = 0
    for path in files:
        with open(path) as f:
            try:
                doc = json.load(f)
            except ValueError as e:
                print(f"{path}: not JSON: {e}")
                bad += 1
                continue
        if isinstance(doc, dict) and "raw_size" in doc:  # a .raw's description
            doc = doc.get("report")
        kind = doc.get("schema") if isinstance(doc, dict) else None
        sid = f"urn:volbake:{kind}"
        if sid not in store:
            print(f"{path}: no schema file for {kind!r} in {sdir}")
            bad += 1
            continue
        used[kind] += 1
        resolver = jsonschema.RefResolver.from_schema(store[sid], store=store)
        v = jsonschema.Draft202012Validator(store[sid], resolver=resolver)
        for e in sorted(v.iter_errors(doc), key=lambda e: list(e.absolute_path)):
            where = "/".join(str(p) for p in e.absolute_path) or "(top)"
            print(f"{path}: {where}: {e.message}")
            bad += 1
    for kind, n in used.items():
        if n == 0:
            print(f"{kind}: no report checked against it")
            bad += 1
    print(f"schema_check: {len(files)} reports, {bad} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
