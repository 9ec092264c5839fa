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
echo "gateway config commands: ok"
