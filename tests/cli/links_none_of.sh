#!/bin/sh
# Usage: links_none_of.sh BINARY MUST_LINK PATTERN
# Passes when ldd lists BINARY's libraries, MUST_LINK among them (proof the listing worked), and
# none matching the extended regular expression PATTERN (case-insensitive).
set -u
libs=$(ldd "$1") || { echo "ldd failed on $1"; exit 1; }
echo "$libs" | grep -q "$2" || { echo "$1 does not link $2: the listing is not what it seems"; exit 1; }
if echo "$libs" | grep -Ei "$3"; then
  echo "$1 links the libraries above"
  exit 1
fi
exit 0
