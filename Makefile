# Thin driver over CMake. `make demo` and `make test` are the two commands README.md names.
SHELL := /bin/bash
JOBS  ?= $(shell nproc)
BUILD ?= build/release
ASAN  ?= build/asan
FUZZ  ?= build/fuzz
# Optimisation of the sanitizer build: -O1 builds in about half the time of -O2 and runs the
# suite within a few per cent of it (docs/testing.md). No debug info: a report names the
# functions from the symbols; for file and line, ASAN_OPT="-O1 -g1".
ASAN_OPT ?= -O1
# Seconds of each bounded libFuzzer run (three readers: Gmsh, LAMMPS data, checkpoint).
FUZZ_SECONDS ?= 45
# clang and libclang-rt-14-dev (libclang_rt.fuzzer) are for the fuzz targets of test-fuzz.
DEB_PACKAGES := cmake g++ make libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev doctest-dev \
                libcli11-dev libbenchmark-dev python3 python3-matplotlib python3-numpy python3-meshio \
                clang libclang-rt-14-dev
# What the tests need beyond that, and the demo does not: gmsh (about 190 MB installed) meshes
# examples/gmsh_slope/slope.geo and the io tests' fresh meshes; OpenMPI builds the bpcm::mpi
# component, whose tests run under mpirun (ctest label mpi). CMake looks for both again at
# every configure while they are missing, so a build folder configured by `make demo` finds them.
TEST_PACKAGES := gmsh libopenmpi-dev openmpi-bin

.PHONY: deps deps-test configure build demo test test-quick test-release test-asan test-fuzz bench format \
        clean

# Installs only the Debian packages that are missing (needs root on a fresh machine); the test
# targets add TEST_PACKAGES.
deps:
	@missing=$$(for p in $(PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing: $$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

PACKAGES ?= $(DEB_PACKAGES)

deps-test:
	@$(MAKE) --no-print-directory deps PACKAGES="$(DEB_PACKAGES) $(TEST_PACKAGES)"

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The flagship example alone: the demo builds no test or benchmark.
demo: configure
	cmake --build $(BUILD) -j $(JOBS) --target rsa_slope
	./scripts/demo.sh $(BUILD)

test: test-release test-asan test-fuzz

# The release suite alone, for the edit-compile loop (`make test` adds the sanitizer and fuzz
# stages). Builds what the tests run (the target bpcm_test_programs), not benchmarks.
test-quick: test-release

test-release: deps-test configure
	cmake --build $(BUILD) -j $(JOBS) --target bpcm_test_programs
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# The suite once more under AddressSanitizer + UndefinedBehaviorSanitizer, less the test cases
# of the suite release_only (long physics runs whose code paths lighter cases take too) and the
# CGAL adaptors' module (its compile is CGAL's templates): docs/testing.md.
test-asan: deps
	cmake -S . -B $(ASAN) -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=$(ASAN_OPT) -DNDEBUG" \
	      -DBPCM_SANITIZE=ON -DBPCM_BUILD_BENCHMARKS=OFF -DBPCM_BUILD_EXAMPLES=OFF \
	      -DBPCM_HEADER_TEST=OFF -DBPCM_WITH_CGAL=OFF -DBPCM_WITH_MPI=OFF
	cmake --build $(ASAN) -j $(JOBS) --target bpcm_test_programs
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(ASAN) --output-on-failure -j $(JOBS) -LE no_sanitize

# Bounded fuzzing of the readers: a stand-alone clang build of three libFuzzer targets
# (fuzz/CMakeLists.txt), each run for FUZZ_SECONDS; a crash, hang or sanitizer report fails.
test-fuzz: deps
	CXX=clang++ cmake -S fuzz -B $(FUZZ) -DBPCM_FUZZ_SECONDS=$(FUZZ_SECONDS)
	cmake --build $(FUZZ) -j $(JOBS)
	ctest --test-dir $(FUZZ) -L fuzz --output-on-failure -j $(JOBS)

bench: build
	./$(BUILD)/bench/bpcm_bench_detect --benchmark_counters_tabular=true

format:
	git ls-files '*.hpp' '*.cpp' | xargs clang-format -i

clean:
	rm -rf build
