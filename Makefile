# The README's two commands: `make demo` serves the page, `make test` runs every test tier.
# Both install what is missing first (tools/setup.sh) and rebuild only what changed.
PORT ?= 8080
# Debian's emscripten needs acorn & co. from Debian's node modules when it links.
EMSDK_ENV := NODE_PATH=/usr/share/nodejs

.PHONY: demo test setup build native wasm face model reproduce bench clean

demo: build
	node tools/serve.mjs --port $(PORT)

test: build
	tests/run_all.sh

setup:
	@tools/setup.sh

build: native wasm face

native: setup
	@test -f build/native/build.ninja || cmake --preset native
	cmake --build build/native

wasm: setup
	@test -f build/wasm/build.ninja || $(EMSDK_ENV) emcmake cmake --preset wasm
	$(EMSDK_ENV) cmake --build build/wasm

# The three.js face's mesh, extracted from the @mediapipe/face_mesh npm package.
FACE_MESH := build/face/canonical_face_mesh.json
# The test avatar (a GLB with ARKit morph targets made by the FAP deformer) needs the wasm FAP table.
TEST_AVATAR := build/face/avhmm_test_avatar.glb
face: setup $(FACE_MESH) $(TEST_AVATAR)
$(FACE_MESH): tools/face/extract_face_mesh.mjs package-lock.json
	node tools/face/extract_face_mesh.mjs --out $@
$(TEST_AVATAR): tools/face/make_test_avatar.mjs tools/face/glb_writer.mjs $(FACE_MESH) web/face/FapDeformer.js web/face/FaceModel.js build/wasm/wasm/avhmm.mjs
	node tools/face/make_test_avatar.mjs --out $@
build/wasm/wasm/avhmm.mjs:  # made by the wasm target (`make build` runs it first)

# The npm package build/package/avhmm-lipsync-VERSION.tgz (tools/package/; docs/package.md).
.PHONY: package
package: wasm face
	node tools/package/make_package.mjs --out build/package

# The shipped default model, rebuilt byte for byte from sources (tools/make_model.sh).
model: native
	tools/make_model.sh

# docs/reproduction.md and its figures (tools/reproduce.sh; REPRODUCE_FULL=1 for the full grid).
reproduce: native
	tools/reproduce.sh

# Every benchmark beside its peers (tests/bench/run_all.sh; needs ../shared).
bench: build
	tests/bench/run_all.sh

clean:
	rm -rf build test-artifacts
