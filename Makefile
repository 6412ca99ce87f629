# Thin wrapper over the CMake presets. `make demo` bakes the built-in scene; `make test` runs all tests.
PRESET ?= release
JOBS ?= $(shell nproc)
OUT ?= out/cornell

.PHONY: deps test-deps configure build demo test asan fuzz clean
deps:
	@bash tools/install-deps.sh
test-deps:
	@bash tools/install-deps.sh --with-tests
configure: deps
	@cmake --preset $(PRESET) >/dev/null
build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)
demo: build
	./build/$(PRESET)/radatlas bake -o $(OUT)
	@# The picture goes beside the bake directory, not in it: a bake refuses to replace a directory
	@# holding files it did not write, so a second `make demo` would fail.
	./build/$(PRESET)/radatlas render $(OUT) -o $(OUT)-preview.png
test: test-deps build
	ctest --preset $(PRESET) -j $(JOBS)
asan:
	$(MAKE) test PRESET=asan
fuzz:
	@bash tools/install-deps.sh --with-fuzz
	@bash tools/fuzz.sh $(FUZZ_SECONDS)
clean:
	rm -rf build
