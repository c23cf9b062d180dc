#!/bin/sh
# The repository explains itself: every document a source file, script or doc
# cites (a docs/ Markdown file) exists, and nothing cites a document outside the
# repository (the project brief's files). Run from the repository root.
set -u
status=0
outside='\(REFERENCE\|INTERFACES\|PLATFORM\|ARCHITECTURE\|PASSIVITY\)\.md\|shared/spec'
bad=$(git grep -n "$outside" -- ':!tests/doc_citations.sh')
if [ -n "$bad" ]; then
  echo "cites a document outside the repository:"
  echo "$bad"
  status=1
fi
for doc in $(git grep -ho 'docs/[A-Za-z0-9_-]*\.md' | sort -u); do
  if [ ! -f "$doc" ]; then
    echo "cited but missing: $doc (cited in: $(git grep -l "$doc" | tr '\n' ' '))"
    status=1
  fi
done
[ "$status" -eq 0 ] && echo "every cited document is in docs/"
exit "$status"
