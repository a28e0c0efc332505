#!/usr/bin/env bash
# expect.sh CODE REGEX -- COMMAND...: runs COMMAND and passes when it exits with CODE and its
# combined output matches the extended regular expression REGEX (ctest's own regex check would
# ignore the exit code).
set -u
code=$1 regex=$2
shift 2
[[ ${1:-} == -- ]] && shift
out=$("$@" 2>&1)
rc=$?
printf '%s\n' "$out"
if [[ $rc -ne $code ]]; then
  echo "expect.sh: exit code $rc, expected $code" >&2
  exit 1
fi
if ! grep -Eq -- "$regex" <<<"$out"; then
  echo "expect.sh: output does not match: $regex" >&2
  exit 1
fi
