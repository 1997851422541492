# Sourced by the boot tests' guest scenarios (guest/scenario.sh, arm64/scenario.sh), after they
# set `unit` (the unit under test) and `label` (how their messages name the scenario and boot).

# The scenario stops at the first failed check, with the unit's status and its last journal
# lines beside the reason.
fail() {
  echo "SCENARIO FAIL ($label): $*" >&2
  systemctl status --no-pager -l "$unit" >&2 || true
  journalctl -b -u "$unit" --no-pager -n 40 >&2 || true
  exit 1
}
prop() { systemctl show -p "$2" --value "$1"; }
wait_for() {  # SECONDS WHAT COMMAND...
  local secs=$1 what=$2 n=0
  shift 2
  until "$@" >/dev/null 2>&1; do
    n=$((n + 1))
    ((n <= secs * 2)) || fail "timed out ($secs s) waiting for $what"
    sleep 0.5
  done
}
