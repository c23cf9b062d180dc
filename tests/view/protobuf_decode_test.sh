#!/bin/sh
# The page's protobuf decoder against protobufjs (tests/clients/protobuf_decode_test.mjs;
# docs/view.md, "Tests"). Skipped (77) without node, protoc or the test
# clients' node_modules (deploy/install-deps.sh installs them).
# Usage: protobuf_decode_test.sh [PROTOC]
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PROTOC=${1:-protoc}
skip() { echo "SKIP protobuf_decode_test: $1" >&2; exit 77; }
command -v node >/dev/null 2>&1 || skip "node is not installed (deploy/install-deps.sh)"
command -v "$PROTOC" >/dev/null 2>&1 || skip "protoc ($PROTOC) is not installed"
[ -d "$ROOT/tests/clients/node_modules/protobufjs" ] ||
  skip "tests/clients/node_modules is missing: run deploy/install-deps.sh"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
"$PROTOC" --include_imports --descriptor_set_out="$TMP/recording.desc" -I "$ROOT/idl" \
  "$ROOT/idl/recording.proto" || exit 1
node "$ROOT/tests/clients/protobuf_decode_test.mjs" "$TMP/recording.desc"
