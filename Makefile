# volbake: one Makefile.  config=release|debug|asan|tsan|coverage picks the flags; objects
# go under build/$(config)/; dependencies come from -MMD -MP.
config ?= release
werror ?= 0
WITH_VDB ?= 1

PREFIX ?= /usr/local
DESTDIR ?=
BINDIR ?= $(PREFIX)/bin
MAN1DIR ?= $(PREFIX)/share/man/man1
SHADERDIR ?= $(PREFIX)/share/volbake/shaders
# where the binary looks for its modules: ../lib/volbake from its own directory
MODDIR = $(dir $(BINDIR))lib/volbake
INSTALL ?= install

JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CC ?= cc
CXX ?= c++
# WITH_VDB=0: no OpenVDB module; .vdb files are refused (exit 3); objects of their own
BUILD := build/$(config)$(if $(filter 0,$(WITH_VDB)),-novdb)

WARN_C := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wcast-qual \
          -Wformat=2 -Wvla -Wundef -Wpointer-arith
WARN_CXX := -Wall -Wextra -Wshadow
# -ffp-contract=off: no FMA contraction, so results do not depend on how the compiler
# schedules a kernel (golden files stay byte-identical across builds).
COMMON := -ffp-contract=off -fno-math-errno -pthread -MMD -MP
ifeq ($(werror),1)
  WARN_C += -Werror
  WARN_CXX += -Werror
endif

ifeq ($(config),release)
  OPT := -O3 -g -DNDEBUG
else ifeq ($(config),debug)
  OPT := -O0 -g
else ifeq ($(config),asan)
  OPT := -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  # GCC 12's sanitizer runtime takes a dynamic TLS block at tls_beg % 4096 == 16 for a
  # pre-2.25 glibc header and reads garbage bounds from it: LeakSanitizer's tracer then
  # dies at exit ("Tracer caught signal 11"), now and then, once worker threads touch the
  # TLS of a dlopen'd module (the .vdb writer's leaves).  Not intercepting __tls_get_addr
  # keeps every leak check and drops only that guess (google/sanitizers#1322).
  export ASAN_OPTIONS := intercept_tls_get_addr=0$(if $(ASAN_OPTIONS),:$(ASAN_OPTIONS))
else ifeq ($(config),tsan)
  # ThreadSanitizer, by hand only (not in make test or .ci/run: CI time; README: Testing).
  # OpenVDB/TBB/OIIO are not instrumented: tests/tsan.supp drops reports only they make.
  OPT := -O1 -g -fsanitize=thread -fno-omit-frame-pointer
  export TSAN_OPTIONS := suppressions=$(abspath tests/tsan.supp)$(if $(TSAN_OPTIONS),:$(TSAN_OPTIONS))
else ifeq ($(config),coverage)
  OPT := -O0 -g --coverage
else
  $(error unknown config '$(config)': use release, debug, asan, tsan or coverage)
endif

CFLAGS_ALL := -std=c11 $(WARN_C) $(COMMON) $(OPT) $(CFLAGS)
CXXFLAGS_ALL := -std=c++17 $(WARN_CXX) $(COMMON) $(OPT) $(CXXFLAGS)
LDFLAGS_ALL := $(OPT) -pthread $(LDFLAGS)

CORE_SRC := $(wildcard src/core/*.c)
IO_SRC := $(wildcard src/io/*.c) $(wildcard src/io/*.cpp)
PIPE_SRC := $(wildcard src/pipeline/*.c)
CLI_SRC := $(wildcard src/cli/*.c)

# The binary is C only; the C++ adapters are modules it loads when a file needs them
# (src/io/io_module.h: start-up, SPEC §7): OpenVDB's and the meshes'.  LIBS links
# everything into one executable (unit tests, fuzzers: they link the modules' objects).
VDB_MOD_SRC := src/io/io_vdb.cpp src/io/io_vdb_tangents.cpp src/io/io_vdb_mesh_band.cpp src/io/io_vdb_bench.cpp \
               src/io/io_terminate.cpp
MESH_MOD_SRC := src/io/io_gltf.cpp src/io/io_obj.cpp src/io/io_terminate.cpp
# OpenImageIO (~0.4 s of start-up, SPEC §7): its module only, not linked by the unit tests
# and fuzzers (LIBS); tests/unit/test_image links it itself
OIIO_MOD_SRC := src/io/io_oiio.cpp src/io/io_terminate.cpp
OIIO_LIBS := -lOpenImageIO -lOpenImageIO_Util
IO_SRC := $(filter-out src/io/io_oiio.cpp,$(IO_SRC))
VDB_LIBS := -lopenvdb -ltbb -lImath-3_1
MESH_LIBS := -ltinygltf -ltinyobjloader
# libOpenEXRCore (C, zlib only): .exr flipbooks without OpenImageIO's start-up (issue 12)
BIN_LIBS := -lpng -lzstd -lOpenEXRCore-3_1 -lz -lm -ldl
LIBS := -lpng -lzstd -lOpenEXRCore-3_1 -lz $(MESH_LIBS) -lm -ldl
ifeq ($(WITH_VDB),1)
  LIBS += $(VDB_LIBS)
  MOD_SRC := $(sort $(VDB_MOD_SRC) $(MESH_MOD_SRC))
  MODULES := $(BUILD)/volbake-vdb.so $(BUILD)/volbake-mesh.so
else
  IO_SRC := $(filter-out $(VDB_MOD_SRC),$(IO_SRC)) src/io/io_terminate.cpp
  MOD_SRC := $(MESH_MOD_SRC)
  MODULES := $(BUILD)/volbake-mesh.so
  CFLAGS_ALL += -DVB_WITH_VDB=0
endif
MODULES += $(BUILD)/volbake-oiio.so

obj = $(patsubst src/%,$(BUILD)/%.o,$(1))
CORE_OBJ := $(call obj,$(CORE_SRC))
LIB_OBJ := $(CORE_OBJ) $(call obj,$(filter %.c,$(IO_SRC))) $(call obj,$(PIPE_SRC))
CLI_OBJ := $(call obj,$(CLI_SRC))
MOD_OBJ := $(call obj,$(MOD_SRC))

BIN := $(BUILD)/volbake

.PHONY: all deps deps-build deps-bench test test-unit test-cli bench demo samples stress mutate asan install uninstall format clean

all: $(BIN) $(MODULES)
ifeq ($(config)$(WITH_VDB),release1)
	@for f in $(BIN) $(MODULES); do b=$${f##*/}; cp $$f build/.$$b.tmp && mv -f build/.$$b.tmp build/$$b; done
endif

$(BUILD)/%.c.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

# the C++ adapters go into modules: position-independent (default visibility: OpenVDB's
# template statics must unify with libopenvdb's, a hidden copy crashes openvdb::initialize)
$(BUILD)/%.cpp.o: src/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS_ALL) -fPIC -c $< -o $@

$(BUILD)/libvolbake.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

# the whole library, exported: the modules call back into it
$(BIN): $(CLI_OBJ) $(BUILD)/libvolbake.a
	$(CC) $(LDFLAGS_ALL) -rdynamic $(CLI_OBJ) -Wl,--whole-archive $(BUILD)/libvolbake.a -Wl,--no-whole-archive \
	  $(BIN_LIBS) -o $@

$(BUILD)/volbake-vdb.so: $(call obj,$(VDB_MOD_SRC))
	$(CXX) -shared $(LDFLAGS_ALL) $^ $(VDB_LIBS) -o $@

$(BUILD)/volbake-mesh.so: $(call obj,$(MESH_MOD_SRC))
	$(CXX) -shared $(LDFLAGS_ALL) $^ $(MESH_LIBS) -o $@

$(BUILD)/volbake-oiio.so: $(call obj,$(OIIO_MOD_SRC))
	$(CXX) -shared $(LDFLAGS_ALL) $^ $(OIIO_LIBS) -o $@

# ---- dependencies: one idempotent script (does nothing when all is installed)
deps:
	@sh scripts/install-deps.sh test
deps-build:
	@sh scripts/install-deps.sh build
deps-bench:
	@sh scripts/install-deps.sh bench

# ---- tests
UNIT_SRC := $(wildcard tests/unit/test_*.c)
UNIT_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC))

$(BUILD)/tests/%: tests/unit/%.c tests/unit/unit.h $(BUILD)/libvolbake.a $(MOD_OBJ)
	@mkdir -p $(dir $@)
	$(CXX) -x c -std=c11 $(filter-out -MMD -MP,$(COMMON)) $(OPT) -Wall -Wextra -Isrc -c $< -o $@.o
	$(CXX) $(LDFLAGS_ALL) $@.o $(MOD_OBJ) $(BUILD)/libvolbake.a $(LIBS) -lcmocka -o $@

# test_manifest tests cli/manifest.c, which is not in libvolbake.a
$(BUILD)/tests/test_manifest: $(BUILD)/cli/manifest.c.o
$(BUILD)/tests/test_manifest: LIBS := $(BUILD)/cli/manifest.c.o $(LIBS)
# test_image links the OpenImageIO module's object (no other unit test pays its start-up)
$(BUILD)/tests/test_image: $(BUILD)/io/io_oiio.cpp.o
$(BUILD)/tests/test_image: LIBS := $(BUILD)/io/io_oiio.cpp.o $(BUILD)/libvolbake.a $(LIBS) $(OIIO_LIBS)

test: deps
	@$(MAKE) --no-print-directory -j$(JOBS) all $(UNIT_BIN)
	@$(MAKE) --no-print-directory fuzz-replay
	@VOLBAKE=$(abspath $(BIN)) sh tests/run-all.sh $(UNIT_BIN)

test-unit: $(UNIT_BIN)
	@sh tests/unit/run.sh $(UNIT_BIN)

test-cli: $(BIN)
	@VOLBAKE=$(abspath $(BIN)) sh tests/cli/run.sh

asan:
	@$(MAKE) --no-print-directory config=asan test

# the numerical stress suite at full size (a million-triangle mesh, larger grids) and its
# file-level cases; make test runs both at the quick size
stress: deps $(BUILD)/tests/test_stress $(BIN)
	VB_STRESS_FULL=1 $(BUILD)/tests/test_stress
	@VOLBAKE=$(abspath $(BIN)) sh tests/cli/run.sh stress/file_cases

bench: deps-bench
	@$(MAKE) --no-print-directory -j$(JOBS) all
	@mkdir -p build/bench
	build/volbake bench -o build/bench $(if $(BENCH_ASSET),--asset $(BENCH_ASSET))

# the mutation round of every input kind through the real binary (tests/fuzz/mutate.py):
# only exit codes 0-5, no signal, no hang, no temporary left; make test runs a quick round
MUTATIONS ?= 1000
mutate: deps $(BIN)
	/usr/bin/python3 tests/fuzz/mutate.py $(BIN) $(BUILD)/mutate --count $(MUTATIONS)

# the golden bake outputs tests/cli/golden/compare.sh compares with cmp, made again (after a
# deliberate change of an output format; README: Contributing)
golden: all
	@sh tests/golden/make.sh $(abspath build/volbake) tests/golden/files

# ---- samples and the demo
SAMPLES := torus64 sphere48_mirror cylinder32_skew
samples: all
	@sh samples/make-samples.sh build/volbake samples

demo: deps-build
	@$(MAKE) --no-print-directory -j$(JOBS) all
	@sh samples/demo.sh build/volbake samples build/demo

# ---- install
install: all
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MAN1DIR)
	$(INSTALL) -m 755 build/volbake $(DESTDIR)$(BINDIR)/volbake
	$(INSTALL) -m 644 man/volbake.1 $(DESTDIR)$(MAN1DIR)/volbake.1
	$(INSTALL) -d $(DESTDIR)$(SHADERDIR)
	$(INSTALL) -m 644 $(wildcard shaders/volbake_tangent.*) $(DESTDIR)$(SHADERDIR)/
	$(INSTALL) -d $(DESTDIR)$(MODDIR)
	$(INSTALL) -m 644 $(addprefix build/,$(notdir $(MODULES))) $(DESTDIR)$(MODDIR)/

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/volbake $(DESTDIR)$(MAN1DIR)/volbake.1
	rm -f $(addprefix $(DESTDIR)$(SHADERDIR)/,$(notdir $(wildcard shaders/volbake_tangent.*)))
	-rmdir $(DESTDIR)$(SHADERDIR) 2>/dev/null
	rm -f $(DESTDIR)$(MODDIR)/volbake-vdb.so $(DESTDIR)$(MODDIR)/volbake-mesh.so $(DESTDIR)$(MODDIR)/volbake-oiio.so
	-rmdir $(DESTDIR)$(MODDIR) 2>/dev/null

FORMAT_SRC = $(wildcard src/*.h src/*/*.c src/*/*.h src/*/*.cpp tests/unit/*.c tests/unit/*.h tests/fuzz/*.c)
format:
	clang-format -i $(FORMAT_SRC)

# the files `make format` would change and how many lines (none on formatted code; exit 1)
.PHONY: format-check golden
format-check:
	@n=0; for f in $(FORMAT_SRC); do \
	  c=$$(clang-format "$$f" | diff "$$f" - | grep -c '^<'); \
	  if [ "$$c" != 0 ]; then echo "$$f: $$c lines"; n=$$((n + c)); fi; \
	done; echo "format-check: $$n lines would change"; [ "$$n" = 0 ]

clean:
	rm -rf build

-include $(wildcard $(BUILD)/*/*.d)

# libFuzzer targets (make fuzz FUZZ_SECONDS=N) and the replay of their corpora that make
# test runs (tests/fuzz/README.md)
include tests/fuzz/fuzz.mk
