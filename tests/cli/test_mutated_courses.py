#!/usr/bin/env python3
"""Randomly mutated course files never crash any subcommand (issue: hardening).

Mutants of every bundled course (byte flips, insertions, truncations; JSON leaves replaced by
extreme, negative, empty or wrongly typed values; keys deleted or invented; obstacle lists blown up)
are run through `check` and `plan` each, `solve` and `fly` on a deterministic subset. A run passes
when it ends with exit 0, 1 or 2 (spec/outputs.md) within its time limit, prints a message when it
is not 0, and writes no output file when it rejects the input (exit 2). Exit 3 (internal error),
any other code and any signal fail the test. Seeded: the same mutants every time.
Usage: test_mutated_courses.py QUADNAV COURSES_DIR [COUNT]
"""
import concurrent.futures
import copy
import json
import os
import random
import subprocess
import sys
import tempfile

quadnav, courses_dir = sys.argv[1], sys.argv[2]
count = int(sys.argv[3]) if len(sys.argv) > 3 else 300
rng = random.Random(20261212)

EXTREMES = [0, -0.0, -1, 1e-300, 5e-324, 1e308, -1e308, 1e12, 0.5, 3, "x", "", None, True,
            [], {}, [1, 2], [[0, 0, 0]], {"a": 1}]


def leaves(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from leaves(v, path + (i,))
    yield path


def set_at(doc, path, value):
    if not path:
        return value
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return doc


def delete_at(doc, path):
    node = doc
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


def mutate_json(text):
    doc = json.loads(text)
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in leaves(doc) if p]
        path = rng.choice(paths)
        kind = rng.random()
        try:
            if kind < 0.55:
                doc = set_at(doc, path, copy.deepcopy(rng.choice(EXTREMES)))
            elif kind < 0.7:
                delete_at(doc, path)
            elif kind < 0.8:
                node = doc
                for p in path[:-1]:
                    node = node[p]
                if isinstance(node, dict):
                    node["unknown_" + str(rng.randint(0, 9))] = 1
            elif kind < 0.9 and isinstance(doc.get("obstacles"), list) and doc["obstacles"]:
                doc["obstacles"] = doc["obstacles"] * rng.choice([2, 50, 400])
            else:
                v = rng.choice([1e-6, 1e6, -1, 0.999999, 1.000001])
                node = doc
                for p in path[:-1]:
                    node = node[p]
                if isinstance(node[path[-1]], (int, float)) and not isinstance(node[path[-1]], bool):
                    node[path[-1]] = node[path[-1]] * v
        except (KeyError, IndexError, TypeError):
            pass
    return json.dumps(doc).encode()


def mutate_bytes(data):
    b = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        kind = rng.random()
        if not b:
            b += bytes([rng.randint(0, 255)])
        elif kind < 0.4:
            b[rng.randrange(len(b))] = rng.randint(0, 255)
        elif kind < 0.6:
            i = rng.randrange(len(b))
            b[i:i] = rng.choice([b"{", b"}", b"[", b"]", b",", b":", b'"', b"-", b"e9", b"\x00",
                                 b"\xff", b"1e400", b"NaN", b"Infinity"])
        elif kind < 0.8:
            i = rng.randrange(len(b))
            del b[i:i + rng.randint(1, 20)]
        else:
            del b[rng.randrange(len(b)):]
    return bytes(b)


def run(args, timeout):
    try:
        p = subprocess.run(args, capture_output=True, timeout=timeout)
        return p.returncode, p.stderr.decode(errors="replace") + p.stdout.decode(errors="replace")
    except subprocess.TimeoutExpired:
        return "hang", ""


def judge(sub, path, rc, text, target):
    """The problems of one run: a crash, a hang, an undocumented code, silence, or stray output."""
    what = "%s %s" % (sub, os.path.basename(path))
    if rc == "hang":
        return ["%s: did not end within 120 s" % what]
    if rc < 0:
        return ["%s: killed by signal %d\n%s" % (what, -rc, text[-2000:])]
    if rc not in (0, 1, 2):
        return ["%s: exit %d\n%s" % (what, rc, text[-2000:])]
    if rc != 0 and not text.strip():
        return ["%s: exit %d without a message" % (what, rc)]
    if rc == 2 and target and os.path.exists(target):
        return ["%s: exit 2 but %s was written" % (what, target)]
    return []


def check_mutant(job):
    index, path, tmp = job
    out = os.path.join(tmp, "out%d" % index)
    problems, codes = [], []

    def run_sub(sub, *args, target=None):
        rc, text = run([quadnav, sub, path, *args, "--time-limit", "60"], timeout=120)
        codes.append((sub, rc))
        problems.extend(judge(sub, path, rc, text, target))
        return rc

    accepted = run_sub("check") == 0
    run_sub("plan", "--out", out + ".csv", target=out + ".csv")
    # The optimising commands on every third accepted mutant each, and on a few rejected ones.
    if (accepted and index % 3 == 0) or index % 50 == 1:
        run_sub("solve", "--out", out + "-solve", target=out + "-solve")
    if (accepted and index % 3 == 1) or index % 50 == 2:
        run_sub("fly", "--no-report", "--perturb", "0.2", "--out", out + "-fly",
                target=out + "-fly")
    return problems, codes


def main():
    sources = sorted(f for f in os.listdir(courses_dir) if f.endswith(".json"))
    with tempfile.TemporaryDirectory() as tmp:
        jobs = []
        for i in range(count):
            src = sources[i % len(sources)]
            data = open(os.path.join(courses_dir, src), "rb").read()
            mutant = mutate_json(data) if i % 2 == 0 else mutate_bytes(data)
            path = os.path.join(tmp, "mutant%03d-%s" % (i, src))
            with open(path, "wb") as f:
                f.write(mutant)
            jobs.append((i, path, tmp))
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as ex:
            results = list(ex.map(check_mutant, jobs))
        tally = {}
        for _, codes in results:
            for sub, rc in codes:
                tally[(sub, rc)] = tally.get((sub, rc), 0) + 1
        print("exit codes: " + ", ".join("%s %s: %d" % (s, rc, n) for (s, rc), n in sorted(tally.items(), key=str)))
        failed = [p for r, _ in results for p in r]
        # The mutants must exercise both sides: accepted courses that plan, and rejected ones.
        for need in [("check", 0), ("check", 2), ("plan", 0)]:
            if tally.get(need, 0) == 0:
                failed.append("no mutant gave %s exit %d: the mutations do not probe both sides" % need)
        for p in failed:
            print("FAIL: " + p)
        if failed:
            # Keep the failing inputs for a regression file.
            keep = os.environ.get("KEEP_DIR")
            if keep:
                os.makedirs(keep, exist_ok=True)
                for (i, path, _), (r, _) in zip(jobs, results):
                    if r:
                        os.replace(path, os.path.join(keep, os.path.basename(path)))
            return 1
    print("mutated courses: %d mutants, every subcommand ended cleanly" % count)
    return 0


sys.exit(main())
