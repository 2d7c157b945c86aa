#!/usr/bin/env bash
# tools/lcm-spy and tools/lcm-logplayer-gui (issue 23): the bus each targets, the log the player
# is given (a run log's one bus, unprefixed), and that LCM's Java classes start on this JDK
# (Debian's own wrappers pass -Xincgc, which Java 17 refuses).
#   lcm_wrappers_test.sh MPCDE_LOG RUN_LOG
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
mpcde_log=$1
run_log=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export MPCDE_BUILD_DIR=$(dirname "$(dirname "$mpcde_log")")
fail() { echo "FAIL: $*" >&2; exit 1; }

# A java that records what it was asked to run, and keeps the log it was given.
mkdir "$work/bin"
cat > "$work/bin/java" <<'STUB'
#!/usr/bin/env bash
printf '%s\n' "$@" > "$WORK/args"
last=${!#}
[ -f "$last" ] && cp "$last" "$WORK/played.lcmlog"
exit 0
STUB
chmod +x "$work/bin/java"

WORK=$work PATH="$work/bin:$PATH" "$root/tools/lcm-logplayer-gui" --drone 2 "$run_log"
grep -qx -- '--lcm-url=udpm://239.255.76.67:7672?ttl=0' "$work/args" || fail "drone 2's bus: $(cat "$work/args")"
grep -q -- '-Xincgc' "$work/args" && fail "-Xincgc passed"
"$mpcde_log" info "$work/played.lcmlog" > "$work/info"
grep -q '^TRACKS ' "$work/info" || fail "drone 2's TRACKS not played unprefixed: $(cat "$work/info")"
grep -q '^D2/' "$work/info" && fail "prefixed channels played"

WORK=$work PATH="$work/bin:$PATH" "$root/tools/lcm-logplayer-gui" --url 'udpm://239.255.76.67:7999?ttl=0' "$run_log"
cmp -s "$work/played.lcmlog" "$run_log" || fail "--url does not play the log as it is"

WORK=$work PATH="$work/bin:$PATH" "$root/tools/lcm-spy" --world --base-port 8000
grep -qx -- '--lcm-url=udpm://239.255.76.67:8000?ttl=0' "$work/args" || fail "the world bus: $(cat "$work/args")"

for bad in "--drone x $run_log" "--drone 1" "--frobnicate $run_log" "--drone 1 /nonexistent.lcmlog"; do
  # shellcheck disable=SC2086
  if WORK=$work PATH="$work/bin:$PATH" "$root/tools/lcm-logplayer-gui" $bad 2> "$work/err"; then
    fail "accepted: $bad"
  fi
  [ -s "$work/err" ] || fail "no message for: $bad"
done

# The real JDK: the player's class loads and gets as far as its window (none here).
# It stays up after that, so it is stopped once it has said so.
JAVA_TOOL_OPTIONS=-Djava.awt.headless=true setsid "$root/tools/lcm-logplayer-gui" --drone 2 "$run_log" \
  > "$work/java.out" 2>&1 &
player=$!
for _ in $(seq 300); do
  grep -q 'HeadlessException' "$work/java.out" && break
  kill -0 "$player" 2> /dev/null || break
  sleep 0.1
done
kill -- -"$player" 2> /dev/null || true
wait "$player" 2> /dev/null || true
grep -q 'HeadlessException' "$work/java.out" || fail "the player did not start: $(tail -5 "$work/java.out")"
grep -qi 'Unrecognized option\|Could not create the Java' "$work/java.out" && fail "the JVM refused: $(cat "$work/java.out")"
echo "lcm wrappers: ok"
