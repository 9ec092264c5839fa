#!/usr/bin/env bash
# Every example config in config/ is valid (hrr-gateway --check-config --skip-files exits 0: the
# production example names keys and a token under /etc/hrr, which a build machine has not) and
# hrr-launch builds its mpirun line (--dry-run), with one app context per rank; hrr-launch refuses a
# broken config with the same lines as hrr-gateway (CONFIG.md §1) and exit 2. The unit verifies and
# its exposure (systemd-analyze security --offline) is at most 4.0.
set -u
gateway=$1 launch=$2 config_dir=$3 broken=$4 unit=${5:-}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
count=0
for config in "$config_dir"/*.json; do
  "$gateway" --check-config "$config" --skip-files >"$work/out" 2>"$work/err" || fail "$config: exit $?: $(cat "$work/err")"
  line=$("$launch" --config "$config" --dry-run 2>"$work/err") || fail "$config: hrr-launch --dry-run exit $?: $(cat "$work/err")"
  nodes=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["nodes"]))' "$config")
  case "$line" in mpirun*hrr-gateway*hrr-displaynode*) ;; *) fail "$config: not an mpirun line: $line" ;; esac
  contexts=$(echo "$line" | grep -o ' : ' | wc -l)
  [ "$contexts" -eq "$nodes" ] || fail "$config: $contexts app contexts after rank 0 for $nodes nodes: $line"
  echo "$(basename "$config"): $(cat "$work/out" | sed 's/^[^:]*: //')"
  count=$((count + 1))
done
[ $count -ge 4 ] || fail "only $count example configs in $config_dir"
"$gateway" --check-config "$broken" 2>"$work/gateway-err"
"$launch" --config "$broken" --dry-run >/dev/null 2>"$work/launch-err"; rc=$?
[ $rc -eq 2 ] || fail "hrr-launch exited $rc on a broken config, not 2"
diff "$work/gateway-err" "$work/launch-err" >/dev/null || fail "hrr-launch's lines differ from hrr-gateway's: $(diff "$work/gateway-err" "$work/launch-err")"
if [ -n "$unit" ]; then
  command -v systemd-analyze >/dev/null || fail "systemd-analyze is missing (Debian's systemd package; ./run installs it)"
  systemd-analyze verify "$unit" >"$work/verify" 2>&1 || fail "systemd-analyze verify $unit: $(cat "$work/verify")"
  [ ! -s "$work/verify" ] || fail "systemd-analyze verify $unit warns: $(cat "$work/verify")"
  systemd-analyze security --offline=yes "$unit" >"$work/security" 2>&1 || fail "systemd-analyze security: $(cat "$work/security")"
  exposure=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' "$work/security")
  [ -n "$exposure" ] || fail "no exposure level in: $(tail -3 "$work/security")"
  awk -v e="$exposure" 'BEGIN { exit !(e <= 4.0) }' || fail "$(basename "$unit"): exposure $exposure, more than 4.0: $(grep '✗' "$work/security")"
  grep -q '^UMask=0077$' "$unit" || fail "the unit sets no UMask=0077"
  echo "$(basename "$unit"): systemd-analyze verify clean, exposure $exposure"
fi
echo "example configs: ok ($count)"
