#!/usr/bin/python3
"""Hostile input (issue 18): seeded random mutations of the shipped problem files, each given to
`lpm check` (which reads, validates, estimates memory, builds every particle and the reference):
every result must be exit 0 (valid) or 2 (bad input, with a message naming the problem file),
within 10 s, never another exit code, a signal or silence. Prints the outcome counts by kind.

    test_mutations.py LPM ROOT [COUNT] [SEED]      (defaults 2500, 1; $LPM_MUTATIONS overrides COUNT)
"""
import collections
import concurrent.futures
import os
import random
import re
import subprocess
import sys
import tempfile

lpm, root = sys.argv[1], sys.argv[2]
# LPM_MUTATIONS overrides the count (scripts/sanitize.sh: each check under ASan starts 20x slower).
count = int(os.environ.get("LPM_MUTATIONS", sys.argv[3] if len(sys.argv) > 3 else 2500))
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 1
rng = random.Random(seed)
problems = sorted(os.path.join(root, "problems", f) for f in os.listdir(os.path.join(root, "problems"))
                  if f.endswith(".toml"))
texts = {p: open(p).read() for p in problems}
number = re.compile(r"(?<![\w.])-?\d+(\.\d*)?([eE][-+]?\d+)?(?![\w.])")
hostile_numbers = ["0", "-1", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "nan", "inf", "-inf", "9007199254740993",
                   "18446744073709551616", "1e400", "0x10", "1_000", "2", "1e9", "1e-9", "3.0", '"1"', "true", "[]", "{}"]


def mutate(text):
    """One mutation of a problem file's text; returns (kind, text)."""
    lines = text.split("\n")
    kind = rng.choice(["number", "number", "number", "scale", "delete_line", "duplicate_line", "swap_lines",
                       "truncate", "byte", "string", "key"])
    if kind in ("number", "scale"):
        spans = [m.span() for m in number.finditer(text)]
        if not spans:
            return kind, text
        a, b = rng.choice(spans)
        if kind == "number":
            new = rng.choice(hostile_numbers)
        else:
            new = repr(float(text[a:b]) * rng.choice([1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, -1.0]))
        return kind, text[:a] + new + text[b:]
    if kind == "delete_line" and lines:
        del lines[rng.randrange(len(lines))]
    elif kind == "duplicate_line" and lines:
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
    elif kind == "swap_lines" and len(lines) > 1:
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "truncate":
        return kind, text[: rng.randrange(len(text) + 1)]
    elif kind == "byte" and text:
        i = rng.randrange(len(text))
        return kind, text[:i] + chr(rng.choice([0, 9, 10, 34, 39, 61, 91, 93, 123, 125, 0xE9, 0x2028])) + text[i + 1:]
    elif kind == "string":
        quoted = [m.span() for m in re.finditer(r'"[^"\n]*"', text)]
        if quoted:
            a, b = rng.choice(quoted)
            return kind, text[:a] + rng.choice(['""', '"x"', '"../../etc"', '"' + "a" * 5000 + '"', "1"]) + text[b:]
    elif kind == "key":
        i = rng.randrange(len(lines)) if lines else 0
        lines.insert(i, rng.choice(["unknown = 1", "[extra]", "[[fluid]]", "spacing = 0.01", "x = [", "= 3"]))
    return kind, "\n".join(lines)


def check_one(job):
    index, source, kind, text = job
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, f"m{index}.toml")
        with open(path, "w", encoding="utf-8", errors="surrogatepass") as f:
            f.write(text)
        try:
            r = subprocess.run([lpm, "check", path], capture_output=True, text=True, timeout=10,
                               env=dict(os.environ, OMP_NUM_THREADS="1"))
        except subprocess.TimeoutExpired:
            return index, source, kind, "timeout", ""
        if r.returncode == 0:
            return index, source, kind, "valid", ""
        if r.returncode == 2 and path in r.stderr:
            return index, source, kind, "bad input", ""
        return index, source, kind, f"exit {r.returncode}", r.stderr[-300:]


jobs = []
for index in range(count):
    source = rng.choice(problems)
    kind, text = mutate(texts[source])
    if rng.random() < 0.3:  # a second mutation on top
        kind2, text = mutate(text)
        kind = kind + "+" + kind2
    jobs.append((index, os.path.basename(source), kind, text))

outcomes = collections.Counter()
by_kind = collections.defaultdict(collections.Counter)
bad = []
with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
    for index, source, kind, outcome, detail in pool.map(check_one, jobs):
        outcomes[outcome] += 1
        by_kind[kind.split("+")[0]][outcome] += 1
        if outcome not in ("valid", "bad input"):
            bad.append((index, source, kind, outcome, detail))
print(f"{count} mutations (seed {seed}): " + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items())))
for kind, c in sorted(by_kind.items()):
    print(f"  {kind:15s} " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
for index, source, kind, outcome, detail in bad[:20]:
    print(f"FAIL: mutation {index} of {source} ({kind}): {outcome}: {detail}")
sys.exit(1 if bad else 0)
