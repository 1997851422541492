#!/usr/bin/env bash
# Debian policy check of the package with Debian 12's lintian: 0 errors and 0 warnings.
# The amd64 package is built by the README's recipe, `cpack -G DEB` in tools/test.sh's build
# tree (configured with the default prefix: the package is for /usr anyway); the arm64 one is
# tools/ci/cross-arm64.sh --package's. Every tag, info ones included, is printed; the info tags
# that remain are explained in docs/deployment.md ("Packages").
# Usage: tools/ci/lintian.sh [--build-dir DIR] [--arm64-dir DIR] [--arm64-advisory]
#   --arm64-advisory  report the arm64 package's tags without failing on them
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build="$here/build" arm64="$here/build-arm64" arm64_advisory=0
while (($#)); do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --arm64-dir) arm64=$2; shift 2 ;;
    --arm64-advisory) arm64_advisory=1; shift ;;
    *) echo "lintian.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
log() { echo "lintian.sh: $*"; }
# Absolute: cpack runs inside the build tree.
build=$(realpath -m "$build") arm64=$(realpath -m "$arm64")

if ! command -v lintian >/dev/null; then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 \
    install -y -qq --no-install-recommends lintian
fi

started=$SECONDS
rm -rf "$build/packages"
(cd "$build" && cpack -G DEB -B "$build/packages" >"$build/cpack.log" 2>&1) ||
  { cat "$build/cpack.log"; log "cpack -G DEB failed in $build"; exit 1; }
amd64_debs=("$build"/packages/*.deb)
log "built ${amd64_debs[*]} in $((SECONDS - started)) s"

# What the package must hold whatever prefix its build tree was configured with: the units
# name /usr/sbin/accelcald and /etc/accelcal/accelcald.toml, which is a conffile; the manual
# pages and the Python example are there.
check_contents() {  # check_contents DEB
  local deb=$1 unit files
  files=$(dpkg-deb --contents "$deb" | awk '{ print $6 }')
  for f in ./usr/sbin/accelcald ./usr/bin/accelctl ./usr/bin/accelcal ./usr/bin/accelcal-gpio-probe \
           ./etc/accelcal/accelcald.toml ./usr/share/man/man8/accelcald.8.gz \
           ./usr/share/man/man1/accelctl.1.gz ./usr/share/man/man1/accelcal.1.gz \
           ./usr/share/man/man1/accelcal-gpio-probe.1.gz ./usr/share/man/man5/accelcald.toml.5.gz \
           ./usr/share/doc/accelcal/copyright ./usr/share/doc/accelcal/changelog.gz \
           ./usr/share/doc/accelcal/examples/accelcal_client.py \
           ./usr/bin/accelcal-mqtt ./usr/share/man/man1/accelcal-mqtt.1.gz \
           ./etc/accelcal/accelcal-mqtt.toml; do
    grep -qxF "$f" <<<"$files" || { log "$(basename "$deb") lacks $f"; return 1; }
  done
  unit=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO --wildcards '*/systemd/system/accelcald.service')
  grep -qx 'ExecStart=/usr/sbin/accelcald --config /etc/accelcal/accelcald.toml' <<<"$unit" ||
    { grep '^ExecStart=' <<<"$unit"; log "the unit does not start /usr/sbin/accelcald with /etc"; return 1; }
  local conffile
  for conffile in /etc/accelcal/accelcald.toml /etc/accelcal/accelcal-mqtt.toml; do
    dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx "$conffile" ||
      { log "$conffile is not a conffile"; return 1; }
  done
  unit=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO --wildcards '*/systemd/system/accelcal-mqtt.service')
  grep -qx 'ExecStart=/usr/bin/accelcal-mqtt --config /etc/accelcal/accelcal-mqtt.toml' <<<"$unit" ||
    { grep '^ExecStart=' <<<"$unit"; log "the bridge's unit does not start /usr/bin/accelcal-mqtt with /etc"; return 1; }
  log "$(basename "$deb"): /usr, /etc, units, manual pages, conffile as expected"
}

check() {  # check DEB FATAL
  local deb=$1 fatal=$2 out status=0
  dpkg-deb --field "$deb" Package Version Architecture Maintainer Depends
  check_contents "$deb" || status=1
  # --fail-on: errors and warnings fail; info and pedantic tags are shown, not fatal.
  out=$(lintian --fail-on error,warning --display-info --tag-display-limit 0 "$deb" 2>&1) ||
    status=$?
  echo "${out:-(no tags)}"
  local errors warnings infos
  errors=$(grep -c '^E: ' <<<"$out" || true)
  warnings=$(grep -c '^W: ' <<<"$out" || true)
  infos=$(grep -c '^I: ' <<<"$out" || true)
  log "$(basename "$deb"): $errors errors, $warnings warnings, $infos info tags"
  if ((status != 0)); then
    if ((fatal)); then return 1; fi
    log "(advisory: not failing on $(basename "$deb"))"
  fi
  return 0
}

failed=0
for deb in "${amd64_debs[@]}"; do check "$deb" 1 || failed=1; done
arm64_debs=("$arm64"/packages/*_arm64.deb)
if [[ -e "${arm64_debs[0]}" ]]; then
  for deb in "${arm64_debs[@]}"; do check "$deb" $((!arm64_advisory)) || failed=1; done
else
  log "no arm64 package in $arm64/packages (run tools/ci/cross-arm64.sh --package first)"
  ((arm64_advisory)) || failed=1
fi
log "done in $((SECONDS - started)) s"
exit $failed
