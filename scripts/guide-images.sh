#!/usr/bin/env bash
# Regenerates the pictures of docs/guide.md in docs/images/ from the bundled
# decks, with ovoid itself, and the outputs the guide and README quote (by
# running every command they show: tests/docs.rs, which fails in the test
# suite when a quoted output is stale). Run it from anywhere after a deck or
# the renderer changes, look at the pictures and the diff, and commit them:
#
#   scripts/guide-images.sh
#
# Every picture must stay at most 150 KB (the script fails otherwise).
set -euo pipefail
cd "$(dirname "$0")/.."

ovoid() { cargo run --release --quiet -- -q "$@"; }
out=docs/images
mkdir -p "$out"

# A contact sheet of every bundled deck.
for deck in decks/*.deck; do
  name=$(basename "$deck" .deck)
  ovoid preview "$deck" --dpi 72 -o "$out/$name.png"
done

# One frame with its pen-up travel and drawing order.
ovoid preview decks/walk.deck --frames 13 --travel --dpi 72 -o "$out/walk-travel.png"
ovoid preview decks/walk.deck --frames 13 --travel --no-optimize --dpi 72 -o "$out/walk-travel-raw.png"

# The same frame as the HP 7475A would draw it, with its plot time.
ovoid preview decks/walk.deck --frames 13 --travel --device hp7475a --dpi 72 -o "$out/walk-hp7475a.png"

# The README's before/after pair: one frame with its creases (the default)
# and without (the report's look).
ovoid preview decks/walk.deck --frames 13 --dpi 72 -o "$out/walk-creases.png"
ovoid preview decks/walk.deck --frames 13 --no-creases --dpi 72 -o "$out/walk-no-creases.png"

# The first walk cycle as an animation (APNG in a .png file, which every
# browser plays and every other viewer shows as its first frame).
ovoid preview decks/walk.deck --frames 1-24 --animate --fps 12 --dpi 36 -o "$out/walk-animated.png"

# The page of `ovoid watch` in headless Chromium (the README's picture),
# taken by its browser test (needs chromium and chromium-driver).
cargo test --quiet --test tests watch_browser:: >/dev/null
cp target/watch-page.png "$out/watch.png"

# The outputs the guide and README quote, from the commands they show.
OVOID_BLESS_DOCS=1 cargo test --quiet --test tests docs:: >/dev/null

limit=$((150 * 1024))
status=0
for f in "$out"/*.png; do
  size=$(stat -c %s "$f")
  printf '%8d  %s\n' "$size" "$f"
  if [ "$size" -gt "$limit" ]; then
    echo "error: $f is larger than 150 KB; lower its --dpi in $0" >&2
    status=1
  fi
done
exit $status
