#!/usr/bin/env bash
# cmake --install puts the programs, the systemd unit (naming the installed hrr-launch), the unit's
# user, the example configs and the docs in place, under a prefix of the test's own.
set -u
build=$1
prefix=$(mktemp -d); trap 'rm -rf "$prefix"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cmake --install "$build" --prefix "$prefix" >"$prefix.log" 2>&1 || fail "cmake --install: $(cat "$prefix.log")"
rm -f "$prefix.log"
for f in bin/hrr-gateway bin/hrr-launch bin/hrr-displaynode lib/systemd/system/hrr-gateway.service lib/sysusers.d/hrr.conf \
         share/hrr/config/cave-10+1.json share/hrr/config/powerwall-2x2.json share/hrr/config/desktop.json share/hrr/config/demo-cave.json \
         share/doc/hrr_gateway/README.md share/doc/hrr_gateway/operations.md share/doc/hrr_gateway/configuration.md; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
for p in hrr-gateway hrr-launch hrr-displaynode; do [ -x "$prefix/bin/$p" ] || fail "$p is not executable"; done
grep -q "^ExecStart=/usr/local/bin/hrr-launch --config /etc/hrr/cluster.json$" "$prefix/lib/systemd/system/hrr-gateway.service" \
  || grep -q "^ExecStart=$(grep -o 'CMAKE_INSTALL_PREFIX:PATH=.*' "$build/CMakeCache.txt" | cut -d= -f2)/bin/hrr-launch" "$prefix/lib/systemd/system/hrr-gateway.service" \
  || fail "the unit does not run the installed hrr-launch: $(grep ExecStart "$prefix/lib/systemd/system/hrr-gateway.service")"
"$prefix/bin/hrr-gateway" --check-config "$prefix/share/hrr/config/cave-10+1.json" --skip-files >/dev/null || fail "the installed CAVE config does not check"
echo "install tree: ok"
