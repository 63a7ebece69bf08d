#!/usr/bin/env python3
"""Scene fuzzer for `pyro`: mutates the shipped scenes and holds the binary to
its contract.

For every mutant, `pyro check` must exit 0 (accepted) or 2 with a message
that names a key or a parse position; a mutant it accepts is then run for a
few steps (`pyro run --max-steps 20` with its end time cut short) and must exit 0, 1 or 2,
and a run that exits 0 must have written no non-finite number to
diagnostics.csv. Never a panic (exit 101), an abort (a signal), a hang (the
time limit) or running out of the memory limit.

Each child runs with a time limit and an address-space limit, so aborts and
hangs are caught too. Mutations: deleted and duplicated lines, numbers
replaced by nan, inf, -inf, 0, a negative, 1e300, 1e-300 or a huge integer,
type flips (a number to a string, a boolean or an array), truncation at a
random byte, and random bytes. The generator is seeded: a run is repeatable.

Usage:
  python3 fuzz/fuzz_scenes.py --pyro target/release/pyro --count 200 [--seed 1]

Exit status 0 when the contract held for every mutant, 1 otherwise (the
offending mutants are kept under --keep, default fuzz-failures/).
"""

import argparse
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")
REPLACEMENTS = ["nan", "inf", "-inf", "0", "0.0", "-1.0", "1e300", "1e-300",
                "18446744073709551615", "-9223372036854775808", "1e12", "3"]
FLIPS = ['"x"', "true", "[1.0, 2.0]", "{}", "[]"]


def mutate(text, rng):
    """One mutant of `text` (a scene file)."""
    lines = text.split("\n")
    kind = rng.choice(["delete", "duplicate", "number", "number", "number",
                       "flip", "truncate", "bytes", "end_key"])
    if kind == "delete" and lines:
        del lines[rng.randrange(len(lines))]
        return "\n".join(lines), kind
    if kind == "duplicate" and lines:
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
        return "\n".join(lines), kind
    if kind in ("number", "flip"):
        spots = [m for m in NUMBER.finditer(text)]
        if spots:
            m = rng.choice(spots)
            new = rng.choice(REPLACEMENTS if kind == "number" else FLIPS)
            return text[:m.start()] + new + text[m.end():], kind
    if kind == "truncate" and text:
        return text[: rng.randrange(len(text))], kind
    if kind == "bytes":
        i = rng.randrange(len(text) + 1)
        junk = "".join(chr(rng.randrange(1, 0x250)) for _ in range(rng.randrange(1, 8)))
        return text[:i] + junk + text[i:], kind
    if kind == "end_key":
        # An unknown key in a random table.
        i = rng.randrange(len(lines) + 1)
        lines.insert(i, "not_a_key = 1.0")
        return "\n".join(lines), kind
    return text, "none"


def limits(memory_bytes):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return apply


def run(cmd, timeout, memory, cwd):
    """(exit code or 'signal N' or 'timeout', stderr text)."""
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, timeout=timeout,
                           preexec_fn=limits(memory), text=True, errors="replace")
    except subprocess.TimeoutExpired:
        return "timeout", ""
    if p.returncode < 0:
        return f"signal {-p.returncode}", p.stderr
    return p.returncode, p.stderr


def short_run(text):
    """The scene with its end time cut short (the run also stops after 20
    steps: a mutant that makes the step tiny is slow, not hung)."""
    text = re.sub(r"(?m)^end\s*=.*$", "end = 0.002", text, count=1)
    return text


def named(stderr):
    """An exit-2 message must name a key (`key`) or a line or parse position."""
    return "`" in stderr or re.search(r"line \d+|:\d+:|:\d+\b", stderr) is not None


def probe_names(text):
    """The scene's probe columns: a point probe with no fluid in reach is a
    documented NaN (docs/robustness.md), not a failure."""
    try:
        import tomllib
        return {p.get("name") for p in tomllib.loads(text).get("probe", [])}
    except Exception:
        return set()


def nonfinite_in(path, skip):
    """A NaN or inf in any diagnostics column but the skipped ones."""
    import csv
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError:
        return False
    if not rows:
        return False
    header = rows[0]
    for row in rows[1:]:
        for name, cell in zip(header, row):
            if name not in skip and cell.strip().lower().lstrip("-") in ("nan", "inf"):
                return True
    return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pyro", default="target/release/pyro")
    ap.add_argument("--scenes", default="scenes")
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check-timeout", type=float, default=10.0)
    ap.add_argument("--run-timeout", type=float, default=60.0)
    ap.add_argument("--memory-gb", type=float, default=4.0)
    ap.add_argument("--max-particles", default="2e5",
                    help="pyro's --max-particles for every child: a scene pyro accepts must fit "
                         "the memory limit (1e7 particles at h = 1.3 dx need 6-20 GB; 2e5 well "
                         "under 4 GB)")
    ap.add_argument("--runs", type=int, default=-1,
                    help="how many accepted mutants to run (-1: all)")
    ap.add_argument("--keep", default="fuzz-failures")
    args = ap.parse_args()

    pyro = os.path.abspath(args.pyro)
    scenes = sorted(os.path.join(args.scenes, f) for f in os.listdir(args.scenes)
                    if f.endswith(".toml"))
    extras = [os.path.join(args.scenes, f) for f in os.listdir(args.scenes)
              if not f.endswith(".toml")]
    sources = [(s, open(s).read()) for s in scenes]
    rng = random.Random(args.seed)
    memory = int(args.memory_gb * 2**30)
    counts = {"accepted": 0, "rejected": 0, "ran": 0, "violations": 0}
    classes = {}
    started = time.time()
    work = tempfile.mkdtemp(prefix="pyro-fuzz-")
    for f in extras:
        shutil.copy(f, work)
    runs_left = args.runs
    failures = []
    for i in range(args.count):
        base, text = rng.choice(sources)
        mutant, kind = mutate(text, rng)
        path = os.path.join(work, "mutant.toml")
        with open(path, "w", errors="replace") as f:
            f.write(mutant)
        cap = ["--max-particles", args.max_particles]
        code, err = run([pyro, "check", path] + cap, args.check_timeout, memory, work)
        problem = None
        if code == 0:
            counts["accepted"] += 1
            if runs_left != 0:
                runs_left -= 1
                short = os.path.join(work, "short.toml")
                with open(short, "w") as f:
                    f.write(short_run(mutant))
                out = os.path.join(work, "out")
                shutil.rmtree(out, ignore_errors=True)
                rc, rerr = run([pyro, "run", short, "--out", out, "--quiet",
                                "--max-steps", "20"] + cap,
                               args.run_timeout, memory, work)
                counts["ran"] += 1
                if rc not in (0, 1, 2):
                    problem = f"run: {rc}: {rerr.strip()[-300:]}"
                elif rc == 0 and nonfinite_in(os.path.join(out, "diagnostics.csv"),
                                              probe_names(mutant)):
                    problem = "run: exit 0 with a non-finite number in diagnostics.csv"
        elif code == 2:
            counts["rejected"] += 1
            if not named(err):
                problem = f"check: exit 2 naming no key or line: {err.strip()[:300]}"
        else:
            problem = f"check: {code}: {err.strip()[-300:]}"
        if problem:
            counts["violations"] += 1
            cls = problem.split(":")[0] + ": " + str(problem.split(":")[1]).strip()
            classes[cls] = classes.get(cls, 0) + 1
            os.makedirs(args.keep, exist_ok=True)
            kept = os.path.join(args.keep, f"mutant_{args.seed}_{i}.toml")
            with open(kept, "w", errors="replace") as f:
                f.write(mutant)
            failures.append((kept, os.path.basename(base), kind, problem))
    shutil.rmtree(work, ignore_errors=True)
    wall = time.time() - started
    for kept, base, kind, problem in failures[:20]:
        print(f"VIOLATION {kept} (from {base}, {kind}): {problem}")
    print(f"{args.count} mutants (seed {args.seed}) in {wall:.0f} s: "
          f"{counts['accepted']} accepted ({counts['ran']} run), {counts['rejected']} rejected "
          f"by name, {counts['violations']} violations {classes if classes else ''}")
    print(f"fuzz: {args.count - counts['violations']} passed, {counts['violations']} failed")
    return 0 if counts["violations"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
