"""Every bundled course and every generated one validates against docs/spec/course.schema.json,
and broken ones (a typo, a missing key, a negative size) do not.
Usage: test_course_schema.py QUADNAV SOURCE_DIR"""
import copy
import json
import pathlib
import subprocess
import sys
import tempfile

import jsonschema  # Debian's python3-jsonschema (scripts/setup.sh)

quadnav, src = sys.argv[1], pathlib.Path(sys.argv[2])
schema = json.loads((src / "docs/spec/course.schema.json").read_text())
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
failed = 0


def check(name, doc, valid):
    global failed
    errors = list(validator.iter_errors(doc))
    if bool(errors) == valid:
        failed += 1
        print(f"FAIL: {name}: expected {'valid' if valid else 'invalid'}, got",
              [e.message for e in errors] or "valid")


courses = sorted((src / "courses").glob("*.json"))
assert courses, "no bundled courses found"
for path in courses:
    check(path.name, json.loads(path.read_text()), True)
with tempfile.TemporaryDirectory() as d:
    for seed in (1, 2, 3):
        out = pathlib.Path(d) / f"gen{seed}.json"
        subprocess.run([quadnav, "generate", "--seed", str(seed), "--obstacles", "1-10",
                        "--rotate", "--out", str(out)], check=True, capture_output=True)
        check(out.name, json.loads(out.read_text()), True)
base = json.loads((src / "courses/default.json").read_text())
broken = {
    "typo": lambda c: c["target"].update({"tolerence": c["target"].pop("tolerance")}),
    "missing box": lambda c: c.pop("box"),
    "negative size": lambda c: c["box"].update({"size": [10, -6, 4]}),
    "wrong format": lambda c: c.update({"format": "quadnav-course/2"}),
    "short center": lambda c: c["obstacles"][0].update({"center": [1.0]}),
    "zero semi-axis": lambda c: c["obstacles"][0].update({"semi_axes": [0.5, 0]}),
    "negative radius": lambda c: c.update({"vehicle": {"radius": -0.1}}),
}
for name, change in broken.items():
    doc = copy.deepcopy(base)
    change(doc)
    check(name, doc, False)
total = len(courses) + 3 + len(broken)
print(f"course schema: {total - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
