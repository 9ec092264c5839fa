#!/usr/bin/env python3
"""docs/configuration.md, the operator's reference installed with the programs, against the loader:
- every key that `hrr-gateway --print-default-config` writes is named on the page (in backticks);
- every config key the page's tables name is one the loader takes: set in a config (to a value of any
  type), `hrr-gateway --check-config --skip-files` never answers `unknown key` for it.

usage: configuration_doc.py HRR-GATEWAY DOCS/CONFIGURATION.MD"""
import json
import os
import re
import subprocess
import sys
import tempfile

gateway, page_path = sys.argv[1:3]
page = open(page_path).read()
problems = []
default = json.loads(subprocess.run([gateway, "--print-default-config"], capture_output=True, text=True, check=True).stdout)


def keys_of(value, prefix=""):
    """Dotted keys of every leaf of the default config; an array of objects contributes its members' keys bare."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from keys_of(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(value, list) and value and all(isinstance(e, dict) for e in value):
        yield prefix
        for e in value:
            for k in e:
                yield k
    else:
        yield prefix


written = sorted(set(keys_of(default)))
for key in written:
    if f"`{key}`" not in page:
        problems.append(f"the default config's key {key} is not on the page")

# The keys the tables name: the first column's backticked names with a section's prefix.
sections = set(default) | {"remote", "status"}
named = []
for line in page.splitlines():
    m = re.match(r"\| `([a-z_]+(?:\.[a-z_]+)+)` \|", line)
    if m and m.group(1).split(".")[0] in sections:
        named.append(m.group(1))
with tempfile.TemporaryDirectory() as work:
    for key in named:
        config = json.loads(json.dumps(default))
        node = config
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                break
        else:
            if parts[-1] not in node:
                node[parts[-1]] = "probe"  # any value: a key the loader knows gets a type error at worst
            path = os.path.join(work, "probe.json")
            with open(path, "w") as f:
                json.dump(config, f)
            out = subprocess.run([gateway, "--check-config", path, "--skip-files"], capture_output=True, text=True)
            pointer = "/" + "/".join(parts)
            if any(line.startswith(pointer + ": unknown key") for line in out.stderr.splitlines()):
                problems.append(f"the page names {key}, which the loader does not take: {out.stderr.strip()}")
            continue
        problems.append(f"the page names {key} below a value that is not an object")

if problems:
    print("\n".join("FAIL: " + p for p in problems))
    raise SystemExit(f"{len(problems)} problem(s)")
print(f"configuration reference: all {len(written)} keys of the default config on the page, all {len(named)} keys it names taken by the loader")
