#!/bin/sh
# The include graph's floors (docs/architecture.md, "Layout"): the pure core
# (common/core, netem/engine) includes only itself and the standard library,
# Eigen; no edge, no DDS, protobuf, Boost, threads, clocks or streams. The
# edges (common/edge) never include the programs built on them.
# Run from the repository root; prints every violation, fails if there is one.
set -u
status=0
core_files=$(git ls-files 'common/core/*.hpp' 'common/core/*.cpp' 'netem/engine/*.hpp' 'netem/engine/*.cpp')
edge_files=$(git ls-files 'common/edge/*.hpp' 'common/edge/*.cpp')

# Quoted includes in the core must stay in the core.
# shellcheck disable=SC2086
bad=$(grep -Hn '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' $core_files |
  grep -v '#[[:space:]]*include[[:space:]]*"\(common/core\|netem/engine\)/')
if [ -n "$bad" ]; then
  echo "core includes something outside the core:"
  echo "$bad"
  status=1
fi
# System headers that would bring threads, clocks, streams or middleware in.
# netem/engine/trace_replay.cpp is the engine's one loader of trace files.
forbidden='<\(thread\|mutex\|condition_variable\|future\|chrono\|atomic\|iostream\|fstream\|filesystem\|ctime\|fastdds/[^>]*\|fastrtps/[^>]*\|boost/[^>]*\|google/protobuf/[^>]*\|pthread\.h\|time\.h\)>'
# shellcheck disable=SC2086
bad=$(grep -Hn "^[[:space:]]*#[[:space:]]*include[[:space:]]*$forbidden" $core_files |
  grep -v '^netem/engine/trace_replay\.cpp:')
if [ -n "$bad" ]; then
  echo "core includes a header of the edges (threads, clocks, I/O, middleware):"
  echo "$bad"
  status=1
fi
# Edges are built on the core, never on the programs.
# shellcheck disable=SC2086
bad=$(grep -Hn '^[[:space:]]*#[[:space:]]*include[[:space:]]*"\(lab\|master\|slave\|tests\)/' $edge_files)
if [ -n "$bad" ]; then
  echo "an edge includes a program's header:"
  echo "$bad"
  status=1
fi
[ "$status" -eq 0 ] && echo "include floors hold ($(echo "$core_files" | wc -l) core files, $(echo "$edge_files" | wc -l) edge files)"
exit "$status"
