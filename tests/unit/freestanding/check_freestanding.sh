#!/usr/bin/env bash
# Freestanding rules for the code that must run on the MCU (libs/foc, libs/motor, libs/control,
# libs/protocol, firmware/app, firmware/hal): only the allowed standard headers (docs/conventions.md),
# focrt's own headers, and no heap, exceptions or RTTI. Prints every violation with file:line.
set -uo pipefail
root=${1:?usage: check_freestanding.sh REPO_ROOT}
allowed='cstdint|cstddef|cmath|limits|type_traits|array|algorithm|utility|span|optional|concepts|bit|cstring|numbers|cfloat|climits|initializer_list|iterator|functional|tuple|compare|version'
dirs=()
for d in libs/foc libs/motor libs/control libs/protocol firmware/app firmware/hal; do
  [[ -d $root/$d ]] && dirs+=("$root/$d")
done
status=0
files=$(find "${dirs[@]}" -type f \( -name '*.hpp' -o -name '*.h' -o -name '*.cpp' \) | sort)
[[ -n $files ]] || { echo "no freestanding sources found under $root"; exit 1; }
count=0
while IFS= read -r f; do
  count=$((count + 1))
  rel=${f#"$root"/}
  # includes: <std> must be on the allow list; "..." must be focrt's own
  while IFS=: read -r line text; do
    hdr=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]([^>"]+)[>"].*/\1/' <<<"$text")
    if [[ $text =~ \< ]]; then
      if ! [[ $hdr =~ ^($allowed)$ ]]; then
        echo "$rel:$line: header <$hdr> is not allowed in freestanding code"
        status=1
      fi
    elif ! [[ $hdr =~ ^focrt/ ]]; then
      echo "$rel:$line: include \"$hdr\" is not a focrt header"
      status=1
    fi
  done < <(grep -nE '^[[:space:]]*#[[:space:]]*include' "$f")
  # heap, exceptions, RTTI (comments stripped crudely: text after // is ignored)
  while IFS=: read -r line text; do
    echo "$rel:$line: heap/exception/RTTI use: ${text#"${text%%[![:space:]]*}"}"
    status=1
  done < <(sed -E 's://.*$::' "$f" | grep -nE '(\bnew[[:space:]]+[A-Za-z_(]|\bdelete[[:space:]]|\bmalloc[[:space:]]*\(|\bcalloc[[:space:]]*\(|\bfree[[:space:]]*\(|\bthrow\b|\btry[[:space:]]*\{|\bcatch[[:space:]]*\(|\bdynamic_cast\b|\btypeid\b)')
done <<<"$files"
echo "checked $count freestanding files"
exit $status
