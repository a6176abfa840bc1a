# tests/fuzz/fuzz.mk: libFuzzer targets for the readers of untrusted bytes and a replay
# of their corpora without libFuzzer (tests/fuzz/README.md).  Read after the top-level
# Makefile's variables (include it at the end of the Makefile, or run
# `make -f Makefile -f tests/fuzz/fuzz.mk ...`); uses BUILD, CC, CXX, CFLAGS_ALL,
# LDFLAGS_ALL, LIBS, CORE_SRC, IO_SRC and PIPE_SRC from there.
#
#   make fuzz [FUZZ_SECONDS=60] [FUZZ_TARGETS="ktx2 raw gltf obj vdb manifest"]
#       clang -fsanitize=fuzzer,address,undefined builds build/fuzz/fuzz_T, then runs each
#       target in turn (never in parallel) for FUZZ_SECONDS on a copy of its corpus
#       (build/fuzz/work/T); findings go to build/fuzz/artifacts/T/, logs to build/fuzz/T.log.
#       Fails if any target found something.
#   make fuzz-replay
#       $(CC) builds $(BUILD)/fuzz-replay/T (tests/fuzz/replay.c + fuzz_T.c + libvolbake.a)
#       and replays tests/fuzz/corpus/T and tests/fuzz/crashes/T; fails if any replay fails.
#       With config=asan the replay runs under ASan/UBSan.

FUZZ_TARGETS ?= ktx2 raw gltf obj vdb manifest coherent
FUZZ_SECONDS ?= 60
FUZZ_CC ?= clang
FUZZ_CXX ?= clang++
FUZZ_RSS_MB ?= 2048
FUZZ_TIMEOUT ?= 10
# extra libFuzzer flags for every target, e.g. FUZZ_FLAGS=-seed=1
FUZZ_FLAGS ?=

# input size limits: a little above the largest seed of each format
FUZZ_MAX_LEN_ktx2 := 32768
FUZZ_MAX_LEN_raw := 32768
FUZZ_MAX_LEN_gltf := 65536
FUZZ_MAX_LEN_obj := 16384
FUZZ_MAX_LEN_vdb := 65536
# manifests: many lines and the 128-word limit fit; the 64 KiB line limit is a CLI test
FUZZ_MAX_LEN_manifest := 8192
# the coherent fetch: a fixed record of 265 bytes (tests/fuzz/fuzz_coherent.c); longer is ignored
FUZZ_MAX_LEN_coherent := 512

# extra libFuzzer flags of one target, and an ERE: a finding whose first frames match it
# is a known third-party one (moved to build/fuzz/artifacts/T/known/, not a failure).
# OpenVDB 10 sizes its zip and blosc chunk buffers by a stored 64-bit length (new char[n]
# in io::unzipFromStream / io::bloscFromStream) before reading them, deep inside the tree
# data where our layout check cannot follow.  Without ASan that is a std::bad_alloc the
# reader reports (VB_E_NOMEM); ASan's operator new aborts instead.  So the VDB target runs
# in fork mode, going on after such findings, which are then sorted by their stacks
# (tests/fuzz/README.md).
FUZZ_OPTS_vdb := -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1
FUZZ_KNOWN_vdb := in openvdb::v10_0::io::(unzipFromStream|bloscFromStream)

FUZZ_DIR := build/fuzz
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# Two UBSan checks are off for third-party header code inlined into io_vdb*.cpp, and only
# there: `alignment` for oneTBB (concurrent_hash_map, through OpenVDB's accessor registry,
# casts its sentinel bucket pointers 1 and 3 to node pointers: a "misaligned downcast"),
# and `bool` for OpenVDB (RootNode::readTopology reads a tile's active flag straight into a
# bool, so a crafted byte is a "load of value 100 for type bool"; any non-zero is true).
FUZZ_IGNORE := $(FUZZ_DIR)/ubsan-ignore.txt
# OpenVDB 10 leaks the node it is reading when a read inside RootNode/InternalNode::
# readTopology throws (a raw `new ChildT` before child->readTopology; tests/fuzz/README.md).
# Those leaks, and only those, are suppressed: a leak of ours has other frames.
FUZZ_LSAN := $(FUZZ_DIR)/lsan-suppressions.txt
FUZZ_ENV = UBSAN_OPTIONS=print_stacktrace=1 LSAN_OPTIONS=suppressions=$(abspath $(FUZZ_LSAN)):print_suppressions=0
FUZZ_COMMON := -g -O1 -ffp-contract=off -fno-math-errno -pthread -MMD -MP $(FUZZ_SAN) -fsanitize=fuzzer-no-link \
               -fsanitize-ignorelist=$(FUZZ_IGNORE)
FUZZ_CFLAGS := -std=c11 $(FUZZ_COMMON)
FUZZ_CXXFLAGS := -std=c++17 $(FUZZ_COMMON)
FUZZ_LDFLAGS := -fsanitize=fuzzer $(FUZZ_SAN) -pthread

FUZZ_LIB_SRC := $(CORE_SRC) $(IO_SRC) $(PIPE_SRC)
FUZZ_LIB_C_OBJ := $(patsubst src/%,$(FUZZ_DIR)/obj/%.o,$(filter %.c,$(FUZZ_LIB_SRC)))
FUZZ_LIB_CXX_OBJ := $(patsubst src/%,$(FUZZ_DIR)/obj/%.o,$(filter %.cpp,$(FUZZ_LIB_SRC)))
FUZZ_LIB := $(FUZZ_DIR)/libvolbake.a
FUZZ_BINS := $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_TARGETS))
# the manifest target also links the CLI (its manifest reader and bake's option parser),
# all of it but main()
FUZZ_CLI_OBJ := $(patsubst src/%,$(FUZZ_DIR)/obj/%.o,$(filter-out src/cli/main.c,$(CLI_SRC)))

FUZZ_REPLAY_DIR := $(BUILD)/fuzz-replay
FUZZ_REPLAY_BINS := $(addprefix $(FUZZ_REPLAY_DIR)/,$(FUZZ_TARGETS))

.PHONY: fuzz fuzz-build fuzz-replay fuzz-clean

# ---- libFuzzer builds (clang, sanitized library objects of their own)
$(FUZZ_IGNORE):
	@mkdir -p $(dir $@)
	@printf '%s\n' '[alignment]' 'src:*/tbb/*' 'src:*/oneapi/*' '[bool]' 'src:*/openvdb/*' > $@

$(FUZZ_LSAN):
	@mkdir -p $(dir $@)
	@printf '%s\n' 'leak:openvdb::*::readTopology' > $@

$(FUZZ_LIB_C_OBJ) $(FUZZ_CLI_OBJ): $(FUZZ_DIR)/obj/%.c.o: src/%.c $(FUZZ_IGNORE)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_LIB_CXX_OBJ): $(FUZZ_DIR)/obj/%.cpp.o: src/%.cpp $(FUZZ_IGNORE)
	@mkdir -p $(dir $@)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -c $< -o $@

$(FUZZ_LIB): $(FUZZ_LIB_C_OBJ) $(FUZZ_LIB_CXX_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(FUZZ_DIR)/obj/fuzz_%.o: tests/fuzz/fuzz_%.c $(FUZZ_IGNORE)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Isrc -c $< -o $@

$(FUZZ_BINS): $(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/fuzz_%.o $(FUZZ_LIB)
	$(FUZZ_CXX) $(FUZZ_LDFLAGS) $< $(filter $(FUZZ_CLI_OBJ),$^) $(FUZZ_LIB_CXX_OBJ) $(FUZZ_LIB) $(LIBS) -o $@

$(FUZZ_DIR)/fuzz_manifest: $(FUZZ_CLI_OBJ)

fuzz-build: $(FUZZ_BINS)

# One target after the other (run: target, max_len, extra flags, known ERE); the corpus in
# tests/fuzz is only copied from.  Every new finding is replayed once to sort it.
fuzz: $(FUZZ_BINS) $(FUZZ_LSAN)
	@fail=0; summary=""; \
	run() { \
	  t=$$1; work=$(FUZZ_DIR)/work/$$t; art=$(FUZZ_DIR)/artifacts/$$t; log=$(FUZZ_DIR)/$$t.log; \
	  mkdir -p $$work $$art/known; \
	  for f in tests/fuzz/corpus/$$t/* tests/fuzz/crashes/$$t/*; do \
	    if [ -f "$$f" ]; then cp "$$f" $$work/; fi; \
	  done; \
	  ls $$art | sort > $$log.before; \
	  echo "fuzz $$t: $(FUZZ_SECONDS) s, corpus $$work, log $$log"; \
	  $(FUZZ_ENV) ./$(FUZZ_DIR)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) \
	    -dict=tests/fuzz/dict/$$t.dict -max_len=$$2 -rss_limit_mb=$(FUZZ_RSS_MB) \
	    -timeout=$(FUZZ_TIMEOUT) -artifact_prefix=$$art/ -print_final_stats=1 $$3 $(FUZZ_FLAGS) \
	    $$work > $$log 2>&1; rc=$$?; \
	  execs=$$(sed -n 's/^stat::number_of_executed_units: *\([0-9][0-9]*\).*/\1/p' $$log | tail -n1); \
	  [ -n "$$execs" ] || execs=$$(sed -n 's/^#\([0-9][0-9]*\)[[:space:]]*DONE.*/\1/p' $$log | tail -n1); \
	  [ -n "$$execs" ] || execs=$$(sed -n 's/^#\([0-9][0-9]*\): cov:.*/\1/p' $$log | tail -n1); \
	  found=0; known=0; \
	  for a in $$(ls $$art | sort | comm -13 $$log.before -); do \
	    [ -f $$art/$$a ] || continue; \
	    if [ -n "$$4" ] && $(FUZZ_ENV) ./$(FUZZ_DIR)/fuzz_$$t -rss_limit_mb=$$(( $(FUZZ_RSS_MB) * 4 )) -malloc_limit_mb=$(FUZZ_RSS_MB) -timeout=$(FUZZ_TIMEOUT) $$art/$$a 2>&1 | \
	         grep -E '^    #([0-9]|1[0-5]) ' | grep -qE "$$4"; then \
	      mv $$art/$$a $$art/known/; known=$$((known + 1)); \
	    else \
	      echo "  $$art/$$a"; found=$$((found + 1)); \
	    fi; \
	  done; \
	  rm -f $$log.before; \
	  if [ $$found != 0 ] || { [ $$rc != 0 ] && [ $$known = 0 ]; }; then \
	    fail=1; status="FOUND $$found (exit $$rc)"; \
	    grep -m1 -E '^==[0-9]+==ERROR|runtime error|^SUMMARY|deadly signal|out-of-memory|timeout' $$log; \
	  else \
	    status="ok"; \
	  fi; \
	  [ $$known = 0 ] || status="$$status, $$known known third-party ($$art/known)"; \
	  line="$$t: $${execs:-?} executions, $$(ls $$work | wc -l) corpus inputs, $$status"; \
	  echo "fuzz $$line"; summary="$$summary  $$line\n"; \
	}; \
	$(foreach t,$(FUZZ_TARGETS),run $(t) $(FUZZ_MAX_LEN_$(t)) '$(FUZZ_OPTS_$(t))' '$(FUZZ_KNOWN_$(t))';) \
	printf "fuzz summary ($(FUZZ_SECONDS) s each):\n$$summary"; exit $$fail

fuzz-clean:
	rm -rf $(FUZZ_DIR)

# ---- replay without libFuzzer ($(CC), the library of the chosen config)
$(FUZZ_REPLAY_DIR)/%.o: tests/fuzz/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Isrc -c $< -o $@

$(FUZZ_REPLAY_BINS): $(FUZZ_REPLAY_DIR)/%: $(FUZZ_REPLAY_DIR)/fuzz_%.o $(FUZZ_REPLAY_DIR)/replay.o \
                     $(MOD_OBJ) $(BUILD)/libvolbake.a
	$(CXX) $(LDFLAGS_ALL) $(filter %.o,$^) $(BUILD)/libvolbake.a $(LIBS) -o $@

$(FUZZ_REPLAY_DIR)/manifest: $(filter-out $(BUILD)/cli/main.c.o,$(CLI_OBJ))

fuzz-replay: $(FUZZ_REPLAY_BINS) $(FUZZ_LSAN)
	@fail=0; for t in $(FUZZ_TARGETS); do \
	  out=$$($(FUZZ_ENV) $(FUZZ_REPLAY_DIR)/$$t tests/fuzz/corpus/$$t tests/fuzz/crashes/$$t 2>&1); rc=$$?; \
	  if [ $$rc = 0 ]; then \
	    echo "ok   fuzz-replay $$t: $$(printf '%s\n' "$$out" | tail -n1)"; \
	  else \
	    printf '%s\n' "$$out"; echo "FAIL fuzz-replay $$t (exit $$rc)"; fail=1; \
	  fi; \
	done; \
	out=$$($(FUZZ_ENV) $(FUZZ_REPLAY_DIR)/vdb --isolate tests/fuzz/isolated/vdb 2>&1); rc=$$?; \
	if [ $$rc = 0 ]; then \
	  echo "ok   fuzz-replay vdb --isolate: $$(printf '%s\n' "$$out" | tail -n1)"; \
	else \
	  printf '%s\n' "$$out"; echo "FAIL fuzz-replay vdb --isolate (exit $$rc)"; fail=1; \
	fi; exit $$fail

-include $(wildcard $(FUZZ_DIR)/obj/*.d $(FUZZ_DIR)/obj/*/*.d $(FUZZ_REPLAY_DIR)/*.d)
