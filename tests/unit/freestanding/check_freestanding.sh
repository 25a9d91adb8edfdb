#!/usr/bin/env bash
# Freestanding rules for the code that must run on the MCU (libs/foc, libs/motor, libs/control,
# libs/protocol, firmware/app, firmware/hal, firmware/can): only the allowed standard headers
# (docs/conventions.md), focrt's own headers (or a file beside the includer), and no heap, exceptions or
# RTTI. Prints every violation as file:line. Host-only code under firmware/can/host is not scanned.
set -uo pipefail
root=${1:?usage: check_freestanding.sh REPO_ROOT}
# Exactly the list in docs/conventions.md.
allowed='cstdint|cstddef|cmath|limits|type_traits|array|algorithm|utility|span|optional|concepts|bit|cstring|numbers|cfloat|climits'
dirs=()
for d in libs/foc libs/motor libs/control libs/protocol firmware/app firmware/hal firmware/can; do
  [[ -d $root/$d ]] && dirs+=("$root/$d")
done
((${#dirs[@]} > 0)) || { echo "no freestanding sources found under $root"; exit 1; }
mapfile -t files < <(find "${dirs[@]}" -path '*/host' -prune -o -type f \( -name '*.hpp' -o -name '*.h' -o -name '*.cpp' \) -print | sort)
((${#files[@]} > 0)) || { echo "no freestanding sources found under $root"; exit 1; }
awk -v root="$root/" -v allowed="^($allowed)\$" '
  FNR == 1 { rel = FILENAME; sub(root, "", rel); dir = FILENAME; sub(/\/[^\/]*$/, "", dir) }
  {
    line = $0
    if (line ~ /^[ \t]*#[ \t]*include/) {
      hdr = line; sub(/^[ \t]*#[ \t]*include[ \t]*[<"]/, "", hdr); sub(/[>"].*$/, "", hdr)
      if (line ~ /include[ \t]*</) {
        if (hdr !~ allowed) { printf "%s:%d: header <%s> is not allowed in freestanding code\n", rel, FNR, hdr; bad = 1 }
      } else if (hdr !~ /^focrt\// && (getline probe < (dir "/" hdr)) < 0) {
        printf "%s:%d: include \"%s\" is neither a focrt header nor a file beside it\n", rel, FNR, hdr; bad = 1
      }
      next
    }
    code = line; sub(/\/\/.*$/, "", code)
    if (code ~ /(^|[^A-Za-z0-9_])(new[ \t]+[A-Za-z_(]|delete[ \t]|malloc[ \t]*\(|calloc[ \t]*\(|free[ \t]*\(|throw([^A-Za-z0-9_]|$)|try[ \t]*\{|catch[ \t]*\(|dynamic_cast|typeid)/) {
      t = line; sub(/^[ \t]+/, "", t)
      printf "%s:%d: heap/exception/RTTI use: %s\n", rel, FNR, t; bad = 1
    }
  }
  END { printf "checked %d freestanding files\n", ARGC - 1; exit bad }
' "${files[@]}"
