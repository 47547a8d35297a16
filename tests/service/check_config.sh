#!/usr/bin/env bash
# fovead --check-config lists every error at once with file:line:column and
# exits 2; a valid file exits 0. Under journald (JOURNAL_STREAM naming
# stderr) messages carry syslog priorities.
set -euo pipefail
fovead=$1 here=$2
tmp=$(mktemp -d /tmp/fovea-check-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
f=$here/data/many_errors.toml
rc=0
"$fovead" --check-config "$f" 2> "$tmp/err" || rc=$?
[ $rc -eq 2 ] || fail "exit status $rc, want 2"
expect=(
  "$f:5:1: key 'colour': unknown key in [screen]"
  "$f:3:12: key 'width_px': -5 is out of range"
  "$f:4:13: key 'height_px': expected a number"
  "$f:11:8: key 'kind': \"sharp\" is not one of"
  "$f:15:10: key 'driver': unknown driver \"nosuch\""
  "$f:21:1: key 'rate': unknown key in an iscan [[device]]"
  "$f:18:1: key 'path': iscan needs the serial device path"
  "$f:8:8: key 'bind': udp bind address \"10.99.99.99\" is not an address of this machine"
)
for e in "${expect[@]}"; do grep -qF "error: $e" "$tmp/err" || fail "missing: $e"$'\n'"$(cat "$tmp/err")"; done
n=$(grep -c '^error: ' "$tmp/err")
[ "$n" -eq ${#expect[@]} ] || fail "$n errors listed, want ${#expect[@]}:"$'\n'"$(cat "$tmp/err")"
grep -q "8 errors; fovead would refuse to start" "$tmp/err" || fail "summary line"
echo "check-config lists all ${#expect[@]} errors: ok"

# A bind address that is not IPv4 at all, and a runtime folder too long for a socket path.
printf '[udp]\nbind = "localhost:80"\n' > "$tmp/bind.toml"
rc=0; "$fovead" --check-config "$tmp/bind.toml" -r "/tmp/$(printf 'x%.0s' {1..120})" 2> "$tmp/err2" || rc=$?
[ $rc -eq 2 ] || fail "bad bind: exit $rc"
grep -q "key 'bind': udp bind address \"localhost:80\" is not an IPv4 address" "$tmp/err2" || fail "bind: $(cat "$tmp/err2")"
grep -q "control socket path .* is longer than 107 bytes" "$tmp/err2" || fail "socket path: $(cat "$tmp/err2")"
# A syntax error stops the TOML parser: one error, said to hide the rest.
printf '[screen\n' > "$tmp/syntax.toml"
rc=0; "$fovead" --check-config "$tmp/syntax.toml" 2> "$tmp/err3" || rc=$?
[ $rc -eq 2 ] && grep -q "syntax.toml:1:.*more may follow" <(cat "$tmp/err3" | tr '\n' ' ') || fail "syntax: $(cat "$tmp/err3")"
printf '[udp]\nbind = "0.0.0.0"\nport = 0\n' > "$tmp/wide.toml"
"$fovead" --check-config "$tmp/wide.toml" 2> "$tmp/err4" > /dev/null || fail "0.0.0.0 is valid: $(cat "$tmp/err4")"
grep -q "^warning: .*wide.toml:2:8: key 'bind': udp bind \"0.0.0.0\" serves other machines.*IPAddressAllow=" "$tmp/err4" \
  || fail "no IPAddressAllow warning: $(cat "$tmp/err4")"
# A seat whose drive home may outlast fovead.service's stop timeout.
printf '[udp]\nport = 0\n[[device]]\nname = "seat"\ndriver = "synthetic_actuator"\nkind = "seat"\n[device.seat]\nexit_timeout_s = 60\n' > "$tmp/seat.toml"
"$fovead" --check-config "$tmp/seat.toml" 2> "$tmp/err6" > /dev/null || fail "a long exit_timeout_s is valid: $(cat "$tmp/err6")"
grep -q '^warning: device "seat": exit_timeout_s = 60 s: fovead.service kills a stop after 20 s' "$tmp/err6" \
  || fail "no exit_timeout_s warning: $(cat "$tmp/err6")"
# A group that does not resolve grants nobody a role: a warning naming it.
printf '[udp]\nport = 0\n\n[access]\noperator_groups = ["fovea-no-such-group"]\n' > "$tmp/groups.toml"
"$fovead" --check-config "$tmp/groups.toml" 2> "$tmp/err5" > /dev/null || fail "a missing group is no error: $(cat "$tmp/err5")"
grep -q '^warning: .*groups.toml:4:.*\[access\] operator_groups: group "fovea-no-such-group" does not resolve' "$tmp/err5" \
  || fail "no warning for the missing group: $(cat "$tmp/err5")"
printf '[udp]\nport = 0\n' > "$tmp/good.toml"
"$fovead" --check-config "$tmp/good.toml" | grep -q "good.toml: ok (1 device)" || fail "good file"
echo "bind, socket path, syntax, seat exit time, missing group, valid file: ok"

# journald priorities: stderr is the journal when JOURNAL_STREAM names it.
run_journal() { # run_journal LOG ARGS...: fovead with stderr = LOG, JOURNAL_STREAM = LOG's dev:inode
  local log=$1; shift; : > "$log"
  JOURNAL_STREAM=$(stat -c '%d:%i' "$log") exec "$fovead" "$@" 2>> "$log"
}
rc=0; (run_journal "$tmp/j1" --config "$tmp/missing.toml" -r "$tmp/run") || rc=$?
[ $rc -eq 2 ] || fail "missing config: exit $rc"
grep -q '^<3>error: configuration error: .*missing.toml: cannot open configuration file' "$tmp/j1" \
  || fail "error priority: $(cat "$tmp/j1")"
(run_journal "$tmp/j2" --config "$tmp/good.toml" -r "$tmp/run") & pid=$!
for _ in $(seq 100); do grep -q running "$tmp/j2" && break; sleep 0.1; done
kill -TERM $pid; wait $pid
grep -q '^<6>running: runtime ' "$tmp/j2" || fail "info priority: $(cat "$tmp/j2")"
# Without the journal: plain lines with the program name.
rc=0; "$fovead" --config "$tmp/missing.toml" -r "$tmp/run" 2> "$tmp/plain" || rc=$?
grep -q '^fovead: error: configuration error' "$tmp/plain" || fail "plain: $(cat "$tmp/plain")"
echo "journald priorities: ok"
