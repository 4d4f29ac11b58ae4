#!/usr/bin/env bash
# Fills fuzz/corpus/<target>/ with seeds from the repository's own files:
# the encounter files of data/ (whole, and their first 40 lines), the
# scenario files of scenarios/, and the campaign files of fuzz/seeds/.
set -euo pipefail
cd "$(dirname "$0")"
root=..
seed() { mkdir -p "corpus/$1"; cp "$2" "corpus/$1/$3"; }
for f in "$root"/data/daidalus/*.daa "$root"/data/daidalus/*.txt "$root"/data/daidalus/*.xyz "$root"/data/mitll/*.txt; do
  name="$(basename "$(dirname "$f")")_$(basename "$f")"
  seed daa_reader "$f" "$name"
  head -n 40 "$f" > "corpus/daa_reader/head_$name"
done
for f in "$root"/scenarios/*.toml "$root"/scenarios/*/*.toml; do
  seed scenario_toml "$f" "$(basename "$(dirname "$f")")_$(basename "$f")"
done
for f in seeds/campaign_toml/*; do seed campaign_toml "$f" "$(basename "$f")"; done
for f in seeds/campaign_resume/*; do
  seed campaign_resume "$f" "$(basename "$f")"
  head -n 3 "$f" > "corpus/campaign_resume/head_$(basename "$f")"
done
