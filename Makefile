# The README's two commands: `make demo` serves the page, `make test` runs every test tier.
# Both install what is missing first (tools/setup.sh) and rebuild only what changed.
PORT ?= 8080
# Debian's emscripten needs acorn & co. from Debian's node modules when it links.
EMSDK_ENV := NODE_PATH=/usr/share/nodejs

.PHONY: demo test setup build native wasm clean

demo: build
	node tools/serve.mjs --port $(PORT)

test: build
	tests/run_all.sh

setup:
	@tools/setup.sh

build: native wasm

native: setup
	@test -f build/native/build.ninja || cmake --preset native
	cmake --build build/native

wasm: setup
	@test -f build/wasm/build.ninja || $(EMSDK_ENV) emcmake cmake --preset wasm
	$(EMSDK_ENV) cmake --build build/wasm

clean:
	rm -rf build test-artifacts
