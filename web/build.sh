#!/usr/bin/env bash
# Builds the web page into web/dist/: index.html, page.js, worker.js, view.js (the live
# preview's renderer, src/light/web/view.js) and pcbend.wasm (the library built for
# wasm32-unknown-unknown with the `web` profile, no `cli` feature). Needs only the Rust
# toolchain and its wasm32 standard library (`rustup target add`, done here); no
# wasm-bindgen: the module's interface is plain exports (web/src/abi.rs).
#
#   bash web/build.sh && python3 -m http.server -d web/dist
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
target=wasm32-unknown-unknown

if ! rustup target list --installed 2>/dev/null | grep -qx "$target"; then
  echo "web/build.sh: installing the Rust standard library for $target (rustup)" >&2
  rustup target add "$target"
fi

cd "$root"
cargo build -p pcbend-web --profile web --target "$target" --locked

dist="$here/dist"
rm -rf "$dist"
mkdir -p "$dist"
cp "$root/target/$target/web/pcbend_web.wasm" "$dist/pcbend.wasm"
cp "$here/index.html" "$here/page.js" "$here/worker.js" "$dist/"
cp "$root/src/light/web/view.js" "$dist/"
raw=$(stat -c %s "$dist/pcbend.wasm")
gz=$(gzip -9 -c "$dist/pcbend.wasm" | wc -c)
echo "web/dist: pcbend.wasm $((raw / 1024)) KiB ($((gz / 1024)) KiB gzipped); serve it with: python3 -m http.server -d web/dist"
