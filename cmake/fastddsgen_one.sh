#!/bin/sh
# Generates one IDL file with fastddsgen into a private scratch folder and copies
# only that type's four files to the output folder (fastddsgen also writes the
# code of every included IDL, which must not be compiled twice).
# usage: fastddsgen_one.sh FASTDDSGEN INCLUDE_DIR IDL_FILE SCRATCH OUT_DIR
set -e
gen="$1"; inc="$2"; idl="$3"; scratch="$4"; out="$5"
type=$(basename "$idl" .idl)
rm -rf "$scratch"; mkdir -p "$scratch/tmp" "$out"
# -t: fastddsgen writes the preprocessed IDL to <tempdir>/<file name>; with the
# shared /tmp two builds generating the same file at once read each other's
# half-written copy ("mismatched input '<EOF>'"). A private folder per run.
if ! "$gen" -typeros2 -replace -cs -t "$scratch/tmp/" -I "$inc" -d "$scratch" "$idl" > "$scratch.log" 2>&1; then
  cat "$scratch.log" >&2; exit 1
fi
if grep -q -i 'error' "$scratch.log"; then cat "$scratch.log" >&2; exit 1; fi
for f in "$type.h" "$type.cxx" "${type}PubSubTypes.h" "${type}PubSubTypes.cxx"; do
  cp "$scratch/$f" "$out/$f"
done
