"""bench/RESULTS.md is written by several report scripts: each owns the part
between its markers and leaves the rest as it is."""
import os
import re


def replace_section(results_path, key, heading, section):
    begin, end = f"<!-- {key}:begin -->", f"<!-- {key}:end -->"
    text = open(results_path).read() if os.path.exists(results_path) else "# Benchmark results\n"
    if begin in text:
        text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: f"{begin}\n{section}\n{end}", text, flags=re.S)
    else:
        text += f"\n## {heading}\n\n{begin}\n{section}\n{end}\n"
    open(results_path, "w").write(text)
