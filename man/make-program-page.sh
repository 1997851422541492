#!/usr/bin/env bash
# Writes a program's manual page from its own --help and --version (help2man), so the page
# cannot drift from the program: each subcommand's --help becomes a subsection of COMMANDS,
# and NAME.h2m beside this script adds what --help cannot say (FILES, EXIT STATUS, SEE ALSO).
# Usage: make-program-page.sh PROGRAM SECTION "WHAT IT IS" VERSION OUTPUT [RUNNER...]
#   RUNNER: how to run PROGRAM's binary (default: the binary path itself; an emulator command
#   and the binary in a cross build).
set -euo pipefail
name=$1 section=$2 what=$3 version=$4 out=$5
shift 5
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/accelcal-man-XXXXXX")
trap 'rm -rf "$work"' EXIT

binary=${*: -1}
# help2man runs one executable: a wrapper carrying the program's name runs the real one.
mkdir -p "$work/bin"
{ echo '#!/bin/sh'; printf 'exec'; printf ' %q' "$@"; echo ' "$@"'; } > "$work/bin/$name"
chmod +x "$work/bin/$name"

roff_escape() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }

include="$work/include.h2m"
: > "$include"
# CLI11 lists subcommands under "Subcommands:" as "  name   description".
mapfile -t subcommands < <("$work/bin/$name" --help |
  awk '/^Subcommands:/ { on = 1; next } on && /^[^ ]/ { on = 0 } on && NF { print $1 }')
if ((${#subcommands[@]})); then
  echo "[COMMANDS]" >> "$include"
  for sub in "${subcommands[@]}"; do
    # CLI11 prints its argv[0] (the binary's path here) in Usage: lines; the page says the name.
    { echo ".SS \"$name $sub\""; echo ".nf"
      "$work/bin/$name" "$sub" --help | sed "s|${binary}|${name}|g" | roff_escape
      echo ".fi"; } >> "$include"
  done
fi
cat "$here/$name.h2m" >> "$include"

help2man --no-info --section "$section" --name "$what" --version-string "$version" \
  --include "$include" --output "$out.tmp" "$work/bin/$name"
mv "$out.tmp" "$out"
