#!/usr/bin/env bash
# hrr-gateway's config commands as CONFIG.md §1 states them: --print-default-config
# writes a valid config (exit 0 and one summary line from --check-config), a broken
# file gets one '<JSON pointer>: <reason>' line per error and exit 2, a missing file exit 1.
# With hrr-displaynode as a third argument: it refuses the broken file with the very same lines
# (CONFIG.md §1), before MPI starts.
set -u
gateway=$1 broken=$2 displaynode=${3:-}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$gateway" --print-default-config >"$work/default.json" || fail "--print-default-config exited $?"
out=$("$gateway" --check-config "$work/default.json" 2>"$work/err"); rc=$?
[ $rc -eq 0 ] || fail "the default config is not valid (exit $rc): $(cat "$work/err")"
[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "expected one summary line, got: $out"
echo "$out" | grep -q "1 screen on 1 node, layout screens" || fail "summary: $out"
"$gateway" --check-config "$broken" >"$work/out" 2>"$work/err"; rc=$?
[ $rc -eq 2 ] || fail "a broken config exited $rc, not 2"
for line in "/remote/adress: unknown key; did you mean 'address'?" "/remote/address: required" \
            "/codecs/jpeg_quality: expected an integer in 1..100, not 0" "/screens/0/top_left: expected an array of 3 finite numbers"; do
  grep -qF "$line" "$work/err" || fail "missing line '$line' in: $(cat "$work/err")"
done
[ ! -s "$work/out" ] || fail "nothing on stdout for an invalid config"
if [ -n "$displaynode" ]; then
  "$displaynode" --config "$broken" >/dev/null 2>"$work/node-err"; rc=$?
  [ $rc -eq 2 ] || fail "hrr-displaynode exited $rc on a broken config, not 2"
  diff "$work/err" "$work/node-err" >/dev/null || fail "hrr-displaynode's lines differ from hrr-gateway's: $(diff "$work/err" "$work/node-err")"
  "$displaynode" --config /nonexistent/cluster.json 2>/dev/null; rc=$?
  [ $rc -eq 1 ] || fail "hrr-displaynode exited $rc on a missing file, not 1"
fi
"$gateway" --check-config /nonexistent/cluster.json 2>/dev/null; rc=$?
[ $rc -eq 1 ] || fail "a missing file exited $rc, not 1"
echo '{"version": 1,,}' >"$work/syntax.json"
"$gateway" --check-config "$work/syntax.json" 2>"$work/err"; rc=$?
[ $rc -eq 2 ] && grep -q "^/: .* at byte 15" "$work/err" || fail "syntax error: exit $rc, $(cat "$work/err")"

# CONFIG.md §3a, protected mode: each open config is refused with its path, exit 2; marked insecure, accepted.
open_config() {  # name, JSON merged into the default config
  python3 - "$work/default.json" "$work/$1.json" "$2" <<'PY'
import json, sys
config = json.load(open(sys.argv[1]))
def merge(a, b):
    for k, v in b.items():
        a[k] = merge(a.get(k, {}), v) if isinstance(v, dict) and isinstance(a.get(k), dict) else v
    return a
json.dump(merge(config, json.loads(sys.argv[3])), open(sys.argv[2], "w"))
PY
}
printf '0123456789abcdef0123\n' >"$work/token"; chmod 600 "$work/token"
printf 'short\n' >"$work/short-token"; chmod 600 "$work/short-token"
printf '0123456789abcdef0123\n' >"$work/shared-token"; chmod 644 "$work/shared-token"
while IFS='|' read -r name patch pointer; do
  open_config "$name" "$patch"
  "$gateway" --check-config "$work/$name.json" >"$work/out" 2>"$work/err"; rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, not 2 ($(cat "$work/err"))"
  grep -q "^$pointer: " "$work/err" || fail "$name: no '$pointer:' line in: $(cat "$work/err")"
  [ "$(wc -l <"$work/err")" -eq 1 ] || fail "$name: more than its one line: $(cat "$work/err")"
  ! grep -q "0123456789abcdef" "$work/err" || fail "$name: the token is shown: $(cat "$work/err")"
  insecure=$(echo "$pointer" | cut -d/ -f2)
  open_config "$name-insecure" "$(python3 -c 'import json,sys; p=json.loads(sys.argv[1]); p.setdefault(sys.argv[2], {})["insecure"]=True; print(json.dumps(p))' "$patch" "$insecure")"
  "$gateway" --check-config "$work/$name-insecure.json" >"$work/out" 2>"$work/err" || fail "$name with $insecure.insecure: exit $?: $(cat "$work/err")"
done <<CASES
status-open|{"status": {"listen": "0.0.0.0:9100"}}|/status/listen
status-named|{"status": {"listen": "cave-head:9100"}}|/status/listen
link-plain|{"remote": {"role": "listen", "address": "0.0.0.0:31000"}}|/remote/address
link-v6|{"remote": {"role": "listen", "address": "[::]:31000"}}|/remote/address
token-short|{"status": {"listen": "0.0.0.0:9100", "token_file": "$work/short-token"}}|/status/token_file
token-shared|{"status": {"listen": "0.0.0.0:9100", "token_file": "$work/shared-token"}}|/status/token_file
CASES
open_config protected '{"status": {"listen": "0.0.0.0:9100", "token_file": "'"$work"'/token"}}'
"$gateway" --check-config "$work/protected.json" >/dev/null 2>"$work/err" || fail "a token file of its owner's: exit $?: $(cat "$work/err")"
# --skip-files: a config whose named files are elsewhere checks; without it, each missing file is a line.
open_config elsewhere '{"status": {"listen": "0.0.0.0:9100", "token_file": "/nonexistent/token"}}'
"$gateway" --check-config "$work/elsewhere.json" --skip-files >/dev/null 2>"$work/err" || fail "--skip-files: exit $?: $(cat "$work/err")"
"$gateway" --check-config "$work/elsewhere.json" >/dev/null 2>"$work/err"; rc=$?
[ $rc -eq 2 ] && grep -q "^/status/token_file: no such file" "$work/err" || fail "a missing token file: exit $rc, $(cat "$work/err")"
"$gateway" --skip-files --print-default-config >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--skip-files without --check-config: exit $rc, not 2"
# Deeper than 32 levels: one line, before any parse.
python3 -c 'print("[" * 20000 + "]" * 20000)' >"$work/deep.json"
"$gateway" --check-config "$work/deep.json" 2>"$work/err"; rc=$?
[ $rc -eq 2 ] && grep -qx "/: objects and arrays nest deeper than 32 levels at byte 32" "$work/err" || fail "20 000 deep: exit $rc, $(cat "$work/err")"
echo "gateway config commands: ok"
