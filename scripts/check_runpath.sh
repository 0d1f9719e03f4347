#!/usr/bin/env bash
# CI step: every ELF file under the given directories (binaries, libraries, plugins, objects)
# has only absolute or $ORIGIN-relative RPATH/RUNPATH entries. The loader reads an empty entry
# (e.g. the trailing ':' of "/a/lib:") or a relative one against the current directory, so a
# library placed there, named like one cfw needs, would run inside cfw.
#   scripts/check_runpath.sh DIR...    exit 0 when all pass; 1 naming each file and entry that does not
set -euo pipefail
(($#)) || { echo "usage: $0 DIR..." >&2; exit 2; }
# One readelf for many files; /dev/null (not ELF) first, so that readelf always prints "File: NAME".
# readelf fails on files that are not ELF: its status says nothing here.
report=$({ find "$@" -type f -exec readelf -d /dev/null {} + 2>/dev/null || true; } | awk '
  /^File: / { file = substr($0, 7); next }
  /^Dynamic section at offset|^There is no dynamic section/ { files++ }
  match($0, /\((RUNPATH|RPATH)\)/) {
    tag = substr($0, RSTART + 1, RLENGTH - 2)
    start = index($0, "[")
    list = substr($0, start + 1, length($0) - start - 1)
    problem = ""
    n = split(list, entry, ":")
    if (substr(list, length(list)) == ":") n++  # split() drops a trailing empty entry
    if (list == "") problem = "is empty"
    for (i = 1; i <= n && problem == ""; i++)
      if (entry[i] == "") problem = "has an empty entry (" i ")"
      else if (entry[i] !~ /^\// && entry[i] !~ /^\$ORIGIN/ && entry[i] !~ /^\$\{ORIGIN\}/) problem = "has the relative entry " entry[i]
    if (problem != "") { print "bad " file ": " tag " [" list "] " problem; bad++ }
  }
  END { print "checked " files + 0 " " bad + 0 }')
grep '^bad ' <<< "$report" | sed 's/^bad /check_runpath: /' >&2 || true
read -r _ checked bad < <(grep '^checked ' <<< "$report")
if ((bad)); then
  echo "check_runpath: FAILED: $bad of $checked ELF files under $* can load libraries from the current directory" >&2
  exit 1
fi
echo "check_runpath: $checked ELF files under $*: every RPATH/RUNPATH entry is absolute or \$ORIGIN-relative"
