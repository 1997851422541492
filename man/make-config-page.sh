#!/usr/bin/env bash
# Writes accelcald.toml(5) from docs/configuration.md (pandoc), so the manual page and the
# documentation are one text: the page is that document with a NAME section in front.
# Usage: make-config-page.sh CONFIGURATION_MD VERSION OUTPUT
set -euo pipefail
md=$1 version=$2 out=$3
{
  echo "# accelcald.toml"
  echo
  echo "## NAME"
  echo
  echo "accelcald.toml - configuration file of accelcald"
  echo
  # The document's own title line is replaced by the page's; its sections follow.
  sed '1{/^# /d}' "$md"
} | pandoc --standalone --from gfm --to man --shift-heading-level-by=-1 \
    --metadata title=ACCELCALD.TOML --metadata section=5 \
    --metadata "footer=accelcal $version" --metadata "header=accelcal manual" |
  # Left-aligned text: the tables' narrow columns of long key names cannot be justified
  # (groff's "cannot adjust line", which lintian reports).
  sed '/^\.TH /a .ad l' > "$out.tmp"
mv "$out.tmp" "$out"
