#!/usr/bin/env bash
# CI for the second libgpiod generation: fetches libgpiod 2.x from <codename>-backports into a
# private prefix (the system keeps its 1.6), configures a second build against it and runs the
# GPIO tests there: the unit tests (gpio.*) and the QEMU scenarios labelled gpio (none with
# ACCELCAL_GPIOD2_VM=0; the daemon scenario only with ACCELCAL_GPIOD2_DAEMON=1).
#
# Usage: tools/ci/gpiod2.sh [--build-dir DIR] [--fetch-only]
# The backports suite is added to a private apt configuration (sources, lists and cache under
# the prefix) whose URIs are those of the Debian source already configured on this machine:
# no mirror is written here. Packages are fetched with `apt-get download` and unpacked with
# `dpkg -x`. The prefix is cached (ACCELCAL_GPIOD2_PREFIX, default
# ${XDG_CACHE_HOME:-~/.cache}/accelcal/libgpiod2-<codename>).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$here/build-gpiod2
fetch_only=0
while (($#)); do
  case $1 in
    --build-dir) build=$2; shift 2 ;;
    --fetch-only) fetch_only=1; shift ;;
    *) echo "gpiod2: unknown argument $1" >&2; exit 2 ;;
  esac
done
die() { echo "gpiod2: FAIL: $*" >&2; exit 1; }

. /etc/os-release
codename=${VERSION_CODENAME:?no VERSION_CODENAME in /etc/os-release}
suite=$codename-backports
prefix=${ACCELCAL_GPIOD2_PREFIX:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/accelcal/libgpiod2-$codename}
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || gcc -print-multiarch)
pcdir=$prefix/usr/lib/$multiarch/pkgconfig

fetch() {
  # The Debian archive this machine already uses: the source that serves the release itself.
  local uri components
  uri=$(apt-get indextargets --format '$(REPO_URI) $(RELEASE)' | awk -v r="$codename" '$2 == r { print $1; exit }')
  [[ -n $uri ]] || die "no configured apt source serves '$codename' (see apt-get indextargets)"
  components=$(apt-get indextargets --format '$(REPO_URI) $(RELEASE) $(COMPONENT)' \
    | awk -v r="$codename" -v u="$uri" '$1 == u && $2 == r { print $3 }' | sort -u | tr '\n' ' ')
  echo "gpiod2: adding $suite from $uri ($components) to a private apt configuration" >&2

  local apt_dir=$prefix/apt
  rm -rf "$apt_dir"
  mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$apt_dir/debs"
  cat > "$apt_dir/backports.sources" <<SOURCES
Types: deb
URIs: $uri
Suites: $suite
Components: $components
SOURCES
  local apt_opts=(-o "Dir::Etc::SourceList=$apt_dir/backports.sources" -o "Dir::Etc::SourceParts=-"
                  -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache"
                  -o "APT::Get::List-Cleanup=0" -o "APT::Sandbox::User=root")
  apt-get "${apt_opts[@]}" update -qq || die "apt-get update of $suite failed"
  local version
  version=$(apt-cache "${apt_opts[@]}" show libgpiod-dev 2>/dev/null \
    | awk '/^Version:/ { print $2 }' | sort -V | tail -1)
  [[ -n $version && ${version%%.*} -ge 2 ]] || die "$suite has no libgpiod-dev 2.x (found '${version:-none}')"
  # The runtime library's package name carries its soname (libgpiod3 for 2.x).
  local runtime
  runtime=$(apt-cache "${apt_opts[@]}" show "libgpiod-dev=$version" \
    | awk -F': ' '/^Depends:/ { print $2 }' | tr ',' '\n' | awk '{ print $1 }' | grep -E '^libgpiod[0-9]+$' | head -1)
  [[ -n $runtime ]] || die "cannot tell the runtime package of libgpiod-dev $version"
  (cd "$apt_dir/debs" && apt-get "${apt_opts[@]}" download "libgpiod-dev=$version" "$runtime=$version") \
    || die "apt-get download libgpiod-dev=$version $runtime=$version failed"
  local deb
  for deb in "$apt_dir"/debs/*.deb; do dpkg -x "$deb" "$prefix" || die "dpkg -x $deb"; done
  [[ -f $pcdir/libgpiod.pc ]] || die "no libgpiod.pc in $pcdir after unpacking"
  # The .pc names /usr; point it at the private prefix so only libgpiod resolves there.
  sed -i "s|^prefix=.*|prefix=$prefix/usr|" "$pcdir/libgpiod.pc"
  echo "$version" > "$prefix/VERSION"
  echo "gpiod2: libgpiod $version unpacked into $prefix" >&2
}

if [[ ! -f $prefix/VERSION || ! -f $pcdir/libgpiod.pc ]]; then fetch; fi
got=$(PKG_CONFIG_PATH=$pcdir pkg-config --modversion libgpiod)
[[ ${got%%.*} -ge 2 ]] || die "pkg-config finds libgpiod $got in $pcdir, not 2.x"
echo "gpiod2: using libgpiod $got from $prefix" >&2
((fetch_only)) && { echo "$pcdir"; exit 0; }

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
mkdir -p "$build"
PKG_CONFIG_PATH=$pcdir${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH} \
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DACCELCAL_WERROR=ON "${launcher[@]}" \
  -DACCELCAL_BUILD_BENCHMARKS=OFF > "$build.configure.log" 2>&1 \
  || { cat "$build.configure.log" >&2; die "configuring $build against libgpiod $got failed"; }
grep -q "ACCELCAL_GPIOD_API:STRING=2" "$build/CMakeCache.txt" \
  || die "$build did not pick libgpiod 2 (ACCELCAL_GPIOD_API in CMakeCache.txt)"

# Only what the GPIO tests need: the unit tests and the probe (it compiles every adapter file
# and drives the QEMU scenario vm.gpio_lines). The daemon scenario (vm.daemon_i2c) needs a
# second full build of accelcald (Ceres and all), so it runs here only with
# ACCELCAL_GPIOD2_DAEMON=1; the code above the adapter interface is the same in both builds.
targets=(accelcal_gpio_tests accelcal-gpio-probe)
vm=${ACCELCAL_GPIOD2_VM:-1}
with_daemon=${ACCELCAL_GPIOD2_DAEMON:-0}
((with_daemon)) && targets+=(accelcald accelctl accelcal_vm_feeder)
known=$(cmake --build "$build" --target help)
existing=()
for t in "${targets[@]}"; do
  grep -q "^$t: " <<<"$known" && existing+=("$t")
done
cmake --build "$build" -j "$(nproc)" --target "${existing[@]}"
cd "$build"
ctest --output-on-failure -R '^gpio\.'
if [[ $vm != 0 ]]; then
  if ((with_daemon)); then
    ctest --output-on-failure -L gpio
  else
    ctest --output-on-failure -L gpio -E '^vm\.daemon_i2c$'
  fi
fi
