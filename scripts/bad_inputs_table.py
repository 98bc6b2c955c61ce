#!/usr/bin/env python3
"""The table-driven part of docs/bad_inputs.md, from the tests themselves.

Runs each bad-input test binary (test/*/…_bad_input_test.cc) with --gtest_output=json;
each case records the error it got (RecordProperty("error", ...), the temporary folder
removed), and the table lists case, kind, the real message and how to run it. Replaces
the part of docs/bad_inputs.md between the two GENERATED markers.

  scripts/bad_inputs_table.py [BUILD_DIR]      # default build
"""
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "build")
DOC = os.path.join(HERE, "docs", "bad_inputs.md")
BEGIN, END = "<!-- GENERATED: scripts/bad_inputs_table.py -->", "<!-- END GENERATED -->"

# (keyword in the case name, kind), first match wins.
KINDS = [
    (r"Missing|Absent|DoesNotExist|WithoutDataCsv|NoImage|NotExist", "missing file"),
    (r"Truncated|Short(?!Line)", "truncated"),
    (r"Unsorted|Duplicate|Repeat", "unsorted/duplicate stamps"),
    (r"Nan|Inf(?!o)|NotFinite", "NaN/Inf"),
    (r"Empty|HeaderOnly|NoFaces|NoNodes|NoWords|NoStamps|Without(Faces|FaceElement|Primitives)", "empty"),
    (r"InvalidYaml|NotANumber|Garbled|Magic|WithoutFilename|ShortLine|Syntax|Unparsable|Bad(Number|Token)|Tab"
     r"|Indentation|NotAMapping|NotAList|Unclosed|Text", "garbled/unparsable"),
    (r"Size|Resolution|Count|Columns|Dimension|NotRigid|Rigid|Rows|Shape|Bit|Length|Fractional", "wrong size/shape"),
    (r"Corrupt|Crc|Version|Bytes|Links|Offset|Trailing", "corrupt map/binary"),
]


def kind_of(name, source):
    for pattern, kind in KINDS:
        if re.search(pattern, name):
            return kind
    # A binary file's remaining cases are corruptions; a text file's are bad values.
    return "corrupt map/binary" if "vocabulary" in source or "map" in source else "bad config/options"


def words(name):
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", name).lower()


def main():
    binaries = []
    for root, _, files in os.walk(os.path.join(BUILD, "test")):
        for f in files:
            if f.startswith("test_") and f.endswith("_bad_input") and os.access(os.path.join(root, f), os.X_OK):
                binaries.append(os.path.join(root, f))
    if not binaries:
        sys.exit(f"error: {BUILD}/test: no *_bad_input test binaries (build the tests first)")
    rows = []
    for b in sorted(binaries):
        module, name = os.path.relpath(b, os.path.join(BUILD, "test")).split(os.sep)
        source = f"test/{module}/{name[len('test_' + module + '_'):]}_test.cc"
        with tempfile.NamedTemporaryFile(suffix=".json") as out:
            subprocess.run([b, f"--gtest_output=json:{out.name}"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, check=False)
            report = json.load(open(out.name))
        for suite in report["testsuites"]:
            for t in suite["testsuite"]:
                if "error" not in t:
                    continue
                case = t["name"].split("/")[-1]
                failed = bool(t.get("failures"))
                error = t["error"].replace("|", "\\|")
                rows.append((kind_of(case, source), words(case), error + (" **(FAILS)**" if failed else ""),
                             f"{source} : `*/{case}`", f"{module}/{name}"))
    order = {k: i for i, (_, k) in enumerate(KINDS)}
    rows.sort(key=lambda r: (order.get(r[0], len(KINDS)), r[3]))
    lines = [BEGIN, "", f"{len(rows)} cases, each its own test; run one with "
             "`build/test/MODULE/test_MODULE_NAME --gtest_filter='*/CASE'`. The message is the one "
             "the library gave when the table was made (the test asserts its file, line and key phrase).",
             "", "| kind | input | what it gets (the message, paths relative to the test's temporary folder) | test : case |",
             "|---|---|---|---|"]
    for k, inp, err, test, _ in rows:
        lines.append(f"| {k} | {inp} | `{err}` | {test} |")
    lines += ["", END]
    doc = open(DOC).read()
    block = "\n".join(lines)
    if BEGIN in doc:
        doc = doc[:doc.index(BEGIN)] + block + doc[doc.index(END) + len(END):]
    else:
        doc = doc.rstrip() + "\n\n## Table-driven cases (generated)\n\n" + block + "\n"
    open(DOC + ".tmp", "w").write(doc)
    os.replace(DOC + ".tmp", DOC)
    print(f"{DOC}: {len(rows)} table-driven cases from {len(binaries)} test programs")


if __name__ == "__main__":
    main()
