#!/usr/bin/env bash
# Regenerates the benchmark suite, environments/suite/, from its specs: each
# environments/specs/suite/FAMILY-VARIANT.json gives environments/suite/FAMILY/VARIANT/
# (the maps and their manifest.json). Deterministic: the same specs give the same bytes, and
# tests/it/suite.rs checks that the checked-in files still do.
#
# usage: scripts/make_suite.sh [OPRC_BINARY]   (default: a release build of this checkout)
set -euo pipefail
cd "$(dirname "$0")/.."

if [ $# -ge 1 ]; then
    oprc=$1
else
    cargo build --release --quiet
    oprc=target/release/oprc
fi

# Maps per variant: enough small and medium ones that each family holds at least 20, fewer
# large ones so that running every policy over the suite stays affordable.
count_of() {
    case $1 in
        small) echo 10 ;;
        medium) echo 8 ;;
        large) echo 4 ;;
        *) echo 6 ;;
    esac
}

rm -rf environments/suite
for spec in environments/specs/suite/*.json; do
    name=$(basename "$spec" .json)
    family=${name%%-*}
    variant=${name#*-}
    "$oprc" generate --spec "$spec" --count "$(count_of "$variant")" --seed 0 \
        --out "environments/suite/$family/$variant"
done
du -sh environments/suite
