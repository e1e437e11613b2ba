# libFuzzer harnesses of the fricomp C code. Every tests/fuzz/<name>_fuzz.c is one
# harness (it defines LLVMFuzzerTestOneInput); its seed corpus is corpus/<name>/ and
# an optional dictionary <name>.dict. Conventions for a new harness: README.md here.
#
#   make -C tests/fuzz            build every harness (clang, libFuzzer + ASan + UBSan)
#   make -C tests/fuzz smoke      run each for SMOKE_SECONDS (CI; the committed corpus first)
#   make -C tests/fuzz fuzz       long runs: FUZZ_SECONDS=600, FUZZ_RUNS=N (executions),
#                                 FUZZ_TARGETS="core core_float", FUZZ_JOBS=1, FUZZ_ARGS=...
#   make -C tests/fuzz replay     no libFuzzer needed: each harness with a plain main()
#                                 (replay_main.c, $(CC) + ASan + UBSan) over its corpus
#   make -C tests/fuzz merge      minimise corpus/<name> + what runs found into corpus/<name>
#   make -C tests/fuzz check-tools   exit 0 when clang can link -fsanitize=fuzzer
#
# New inputs that a run finds go to build/corpus/<target>/ (the committed corpus is read,
# never written); a crash, timeout or leak goes to build/artifacts/<target>/ and makes
# the run exit non-zero. Reproduce one with `build/<target> build/artifacts/<target>/crash-...`.

CLANG   ?= clang
CC      ?= cc
ROOT    := ../..
CORE    := $(ROOT)/csrc/fricomp
RT      := $(ROOT)/rt
BUILD   := build
CORE_SRC := $(wildcard $(CORE)/*.c)
HEADERS  := $(wildcard $(CORE)/*.h $(RT)/*.h)

HARNESSES := $(patsubst %_fuzz.c,%,$(wildcard *_fuzz.c))
# harnesses also built in single precision, as <name>_float (the firmware's precision)
FLOAT_HARNESSES := core
TARGETS := $(HARNESSES) $(addsuffix _float,$(filter $(FLOAT_HARNESSES),$(HARNESSES)))
# sources a harness needs besides the core: EXTRA_SRC_<name>
EXTRA_SRC_params := $(RT)/params_json.c
# longest input libFuzzer generates: MAXLEN_<name> (default 4096)
MAXLEN_DEFAULT := 4096

base = $(patsubst %_float,%,$(1))
maxlen = $(or $(MAXLEN_$(call base,$(1))),$(MAXLEN_DEFAULT))
dict = $(if $(wildcard $(call base,$(1)).dict),-dict=$(call base,$(1)).dict)
precision = $(if $(filter %_float,$(1)),-DFC_USE_FLOAT)

SAN := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer
CFLAGS_FUZZ := -std=c99 -g -O2 -Wall -Wextra -Werror -I$(CORE) -I$(RT)
# LeakSanitizer needs ptrace, which some containers forbid; the core never allocates.
export ASAN_OPTIONS := detect_leaks=0:abort_on_error=0
export UBSAN_OPTIONS := print_stacktrace=1
LIBFUZZER_OPTS = -max_len=$(call maxlen,$(1)) -timeout=10 -rss_limit_mb=2048 -detect_leaks=0 \
	-print_final_stats=1 -artifact_prefix=$(BUILD)/artifacts/$(1)/ $(call dict,$(1))

SMOKE_SECONDS ?= 8
FUZZ_SECONDS  ?= 600
FUZZ_RUNS     ?=
FUZZ_JOBS     ?= 1
FUZZ_TARGETS  ?= $(TARGETS)
FUZZ_ARGS     ?=

.PHONY: all smoke fuzz replay merge check-tools clean

all: $(addprefix $(BUILD)/,$(TARGETS))

check-tools:
	@d=$$(mktemp -d) && \
	printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' > $$d/p.c && \
	$(CLANG) -fsanitize=fuzzer,address,undefined -o $$d/p $$d/p.c >/dev/null 2>&1; st=$$?; rm -rf $$d; exit $$st

define harness_rules
$(BUILD)/$(1): $(call base,$(1))_fuzz.c $(CORE_SRC) $(EXTRA_SRC_$(call base,$(1))) $(HEADERS) | $(BUILD)
	$$(CLANG) $$(CFLAGS_FUZZ) $(call precision,$(1)) -fsanitize=fuzzer $$(SAN) -o $$@ \
	  $(call base,$(1))_fuzz.c $$(CORE_SRC) $(EXTRA_SRC_$(call base,$(1))) -lm
$(BUILD)/replay_$(1): $(call base,$(1))_fuzz.c replay_main.c $(CORE_SRC) $(EXTRA_SRC_$(call base,$(1))) $(HEADERS) | $(BUILD)
	$$(CC) $$(CFLAGS_FUZZ) $(call precision,$(1)) $$(SAN) -o $$@ \
	  $(call base,$(1))_fuzz.c replay_main.c $$(CORE_SRC) $(EXTRA_SRC_$(call base,$(1))) -lm
smoke-$(1): $(BUILD)/$(1)
	@mkdir -p $(BUILD)/corpus/$(1) $(BUILD)/artifacts/$(1)
	./$(BUILD)/$(1) $(call LIBFUZZER_OPTS,$(1)) -max_total_time=$(SMOKE_SECONDS) \
	  $(BUILD)/corpus/$(1) corpus/$(call base,$(1)) 2>$(BUILD)/smoke-$(1).log \
	  || { tail -40 $(BUILD)/smoke-$(1).log; exit 1; }
	@grep -E '^stat::number_of_executed_units' $(BUILD)/smoke-$(1).log \
	  | sed 's/.*: */fuzz smoke $(1): executions /; s/$$$$/, 0 findings/'
fuzz-$(1): $(BUILD)/$(1)
	@mkdir -p $(BUILD)/corpus/$(1) $(BUILD)/artifacts/$(1)
	./$(BUILD)/$(1) $(call LIBFUZZER_OPTS,$(1)) -max_total_time=$(FUZZ_SECONDS) \
	  $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS)) $(if $(filter-out 1,$(FUZZ_JOBS)),-jobs=$(FUZZ_JOBS) -workers=$(FUZZ_JOBS)) \
	  $(FUZZ_ARGS) $(BUILD)/corpus/$(1) corpus/$(call base,$(1))
replay-$(1): $(BUILD)/replay_$(1)
	./$(BUILD)/replay_$(1) corpus/$(call base,$(1))
merge-$(1): $(BUILD)/$(1)
	rm -rf $(BUILD)/merged/$(1) && mkdir -p $(BUILD)/merged/$(1) $(BUILD)/corpus/$(1)
	./$(BUILD)/$(1) -merge=1 -max_len=$(call maxlen,$(1)) -detect_leaks=0 $(BUILD)/merged/$(1) \
	  corpus/$(call base,$(1)) $(BUILD)/corpus/$(1)
	rm -f corpus/$(call base,$(1))/* && cp $(BUILD)/merged/$(1)/* corpus/$(call base,$(1))/
endef
$(foreach t,$(TARGETS),$(eval $(call harness_rules,$(t))))

smoke: $(addprefix smoke-,$(TARGETS))
fuzz: $(addprefix fuzz-,$(FUZZ_TARGETS))
replay: $(addprefix replay-,$(TARGETS))
merge: $(addprefix merge-,$(filter-out %_float,$(FUZZ_TARGETS)))

$(BUILD):
	mkdir -p $@

clean:
	rm -rf $(BUILD)
