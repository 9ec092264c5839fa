"""bench/RESULTS.md is written by several report scripts: each owns the part
between its markers and leaves the rest as it is. Each section opens with
where its figures come from: the committed JSON it was made from, and the
commit and date of the run that wrote that JSON (bench/results/provenance.json,
which `./run bench` writes before it measures). bench/reports.py writes every
section and checks, in ./run test, that the committed RESULTS.md is what the
committed JSON gives."""
import datetime
import json
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def provenance(results_dir):
    """{commit, date, clean} of the run that wrote the JSON in `results_dir`; {} when it says nothing."""
    path = os.path.join(results_dir, "provenance.json")
    return json.load(open(path)) if os.path.exists(path) else {}


def run_identity():
    """{commit, clean, date}: the commit of the code being measured, whether the tree had changes beyond it
    (tracked files only), and today's date."""
    def git(*args):
        return subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True).stdout.strip()
    # The results being written (bench/results, and RESULTS.md made from them) are no change to the code measured.
    changes = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)bench/results", ":(exclude)bench/RESULTS.md")
    return {"commit": git("rev-parse", "--short=10", "HEAD"), "clean": changes == "",
            "date": datetime.date.today().isoformat()}


def write_provenance(results_dir):
    """What `./run bench` records before it measures (run_identity)."""
    record = run_identity()
    with open(os.path.join(results_dir, "provenance.json"), "w") as f:
        json.dump(record, f, indent=1)
    return record


def source_line(sources):
    """"From `bench/results/x.json`, measured at commit abc on 2026-12-24." for the section's files."""
    dirs = {os.path.dirname(os.path.abspath(s)) for s in sources}
    record = provenance(next(iter(dirs))) if len(dirs) == 1 else {}
    names = ", ".join(f"`{os.path.relpath(os.path.abspath(s), ROOT)}`" for s in sources)
    if not record:
        return f"From {names} (no provenance.json beside it: commit and date unknown)."
    dirty = "" if record.get("clean", True) else " with uncommitted changes"
    return f"From {names}, measured at commit `{record['commit']}`{dirty} on {record['date']}."


def replace_section(results_path, key, heading, section, sources=()):
    begin, end = f"<!-- {key}:begin -->", f"<!-- {key}:end -->"
    if sources:
        section = source_line(sources) + "\n\n" + section
    text = open(results_path).read() if os.path.exists(results_path) else "# Benchmark results\n"
    if begin in text:
        text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: f"{begin}\n{section}\n{end}", text, flags=re.S)
    else:
        text += f"\n## {heading}\n\n{begin}\n{section}\n{end}\n"
    open(results_path, "w").write(text)


if __name__ == "__main__":
    import sys
    print(json.dumps(write_provenance(sys.argv[1])))
