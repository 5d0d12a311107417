#!/usr/bin/env bash
# Plays a trial's LCM log with lcm-logplayer, for lcm-spy (tools/spy.sh) or any LCM subscriber
# (`make replay TRIAL=trials/<folder> [SPEED=x]` runs it).
#   tools/replay.sh TRIAL [--speed X] [--url URL]
#   TRIAL       (after -- when it starts with '-') a trial folder (its LCM log is TRIAL/trial.lcmlog) or an lcm-logger file
#   --speed X   playback speed multiplier, in (0, 1000] (default 1: the wall-clock pace of the recording)
#   --url URL   where to publish (default udpm://239.255.76.67:7667?ttl=0: the trials' multicast
#               group and ttl on LCM's default port, where tools/spy.sh listens by default; a
#               live trial used a random port, not recorded, so a replay never disturbs it)
# Exit status: lcm-logplayer's own (0 at the end of the log); 2 for a missing TRIAL, a folder
# without trial.lcmlog, or bad options.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
url="udpm://239.255.76.67:7667?ttl=0" speed=1 trial=""

die() { echo "replay: $*" >&2; exit 2; }
while (($#)); do
  case "$1" in
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    --speed) (($# >= 2)) || die "--speed needs a value"; speed="$2"; shift 2 ;;
    --speed=*) speed="${1#--speed=}"; shift ;;
    --url) (($# >= 2)) || die "--url needs a value"; url="$2"; shift 2 ;;
    --url=*) url="${1#--url=}"; shift ;;
    --) shift; (($# <= 1)) || die "one TRIAL only (got $*)"
        (($# == 0)) || { [[ -z "$trial" ]] || die "one TRIAL only (got '$trial' and '$1')"
                         trial="$1"; shift; } ;;
    -*) die "unknown option '$1' (see --help; a TRIAL starting with '-' goes after --)" ;;
    *) [[ -z "$trial" ]] || die "one TRIAL only (got '$trial' and '$1')"; trial="$1"; shift ;;
  esac
done

[[ -n "$trial" ]] || die "no trial given: make replay TRIAL=trials/<folder> (a folder written by \
make hil, holding trial.lcmlog)"
if [[ -d "$trial" ]]; then
  log="$trial/trial.lcmlog"
  [[ -e "$log" ]] || die "$trial has no LCM log ($log missing): not a trial folder, or its \
trial stopped before lcm-logger opened the log"
  [[ -f "$log" ]] || die "$log is not a regular file: not an LCM log"
elif [[ -f "$trial" ]]; then
  log="$trial"
elif [[ -e "$trial" ]]; then
  die "TRIAL $trial: not a regular file or a folder (an LCM log is a file)"
else
  die "TRIAL $trial: no such folder or file"
fi
[[ -s "$log" ]] || die "$log is empty: nothing to play"
[[ "$speed" =~ ^([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$ ]] &&
  awk -v s="$speed" 'BEGIN { exit !(s > 0 && s <= 1000) }' ||
  die "--speed $speed: want a number > 0 and at most 1000 (e.g. 0.5, 2, 1e2)"

player="$root/.venv/bin/lcm-logplayer"
[[ -x "$player" ]] || die "$player missing: run make setup (the venv's lcm package has it)"
echo "replay: $log at ${speed}x on $url"
exec "$player" "--speed=$speed" "--lcm-url=$url" "$log"
