#!/bin/sh
# Runs a test in a private network namespace with only the loopback interface up, so Aravis's
# GigE discovery broadcasts reach nothing but the fake camera. Exit 77 (ctest: skipped) where
# network namespaces are not available.
if ! unshare -n true 2>/dev/null; then
  echo "SKIPPED: network namespaces (unshare -n) are not available here"
  exit 77
fi
exec unshare -n sh -c 'ip link set lo up 2>/dev/null || ifconfig lo up 2>/dev/null; exec "$@"' sh "$@"
