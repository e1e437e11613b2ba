# C tests of the fricomp core, built from the real sources in three variants:
#   double   the default build
#   float    -DFC_USE_FLOAT (single precision, as on an MCU with an FPU)
#   asan     double under AddressSanitizer + UndefinedBehaviorSanitizer
#   notext   float with -DFC_NO_FIELD_TEXT (no field names in flash: same statuses, fields "")
# Every variant: -std=c99 -Wall -Wextra -Werror -pedantic. `make all` builds and runs
# every test program (TESTS) in every variant, and test_cxx.cpp: the public headers from C++
# ($(CXX) -std=c++11 and -std=c++17, double and float) linked against the core built as C,
# and firmware_doc.py: docs/firmware.md's file list and C examples, built and run.

CC      ?= cc
SRC_DIR := ../../csrc/fricomp
SOURCES := $(wildcard $(SRC_DIR)/*.c)
HEADERS := $(wildcard $(SRC_DIR)/*.h) check.h
BUILD   := build
WARN    := -std=c99 -Wall -Wextra -Werror -pedantic
CFLAGS_COMMON := $(WARN) -O2 -g -I$(SRC_DIR)
SAN     := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer

TESTS    := test_core test_baselines test_params test_commission test_learning test_validate
VARIANTS := double float asan notext
FLAGS_double :=
FLAGS_float  := -DFC_USE_FLOAT
FLAGS_notext := -DFC_USE_FLOAT -DFC_NO_FIELD_TEXT
FLAGS_asan   := -O1 $(SAN)
RUNS := $(foreach t,$(TESTS),$(foreach v,$(VARIANTS),run-$(t)-$(v)))
CXX_STDS := c++11 c++17
CXX_VARIANTS := double float
CXX_RUNS := $(foreach s,$(CXX_STDS),$(foreach v,$(CXX_VARIANTS),run-cxx-$(s)-$(v)))

.PHONY: all clean $(RUNS) $(CXX_RUNS) run-firmware-doc

all: $(RUNS) $(CXX_RUNS) run-firmware-doc

# docs/firmware.md followed as written: its file list and its C examples built and run
run-firmware-doc:
	python3 firmware_doc.py $(CC)

$(BUILD):
	mkdir -p $@

define test_rules
$(BUILD)/$(1)_$(2): $(1).c $(SOURCES) $(HEADERS) | $(BUILD)
	$$(CC) $$(CFLAGS_COMMON) $$(FLAGS_$(2)) -o $$@ $(1).c $$(SOURCES) -lm
# detect_leaks is off only because LeakSanitizer needs ptrace, which some
# containers forbid; the core never allocates, so there is nothing to leak.
run-$(1)-$(2): $(BUILD)/$(1)_$(2)
	ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 ./$$<
endef
$(foreach t,$(TESTS),$(foreach v,$(VARIANTS),$(eval $(call test_rules,$(t),$(v)))))

# The core compiled as C, once per precision, for the C++ test to link
define core_rules
$(BUILD)/core-$(1)/%.o: $(SRC_DIR)/%.c $(HEADERS)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_COMMON) $$(FLAGS_$(1)) -c -o $$@ $$<
endef
$(foreach v,$(CXX_VARIANTS),$(eval $(call core_rules,$(v))))
define cxx_rules
$(BUILD)/test_cxx_$(1)_$(2): test_cxx.cpp $(patsubst $(SRC_DIR)/%.c,$(BUILD)/core-$(2)/%.o,$(SOURCES)) $(HEADERS)
	$$(CXX) -std=$(1) -Wall -Wextra -Werror -pedantic -O2 -g -I$$(SRC_DIR) $$(FLAGS_$(2)) -o $$@ test_cxx.cpp \
	  $(patsubst $(SRC_DIR)/%.c,$(BUILD)/core-$(2)/%.o,$(SOURCES)) -lm
run-cxx-$(1)-$(2):
	@if command -v $$(CXX) >/dev/null; then $$(MAKE) -s $(BUILD)/test_cxx_$(1)_$(2) && ./$(BUILD)/test_cxx_$(1)_$(2); \
	  else echo "test_cxx: SKIPPED, no C++ compiler ($$(CXX))"; fi
endef
$(foreach s,$(CXX_STDS),$(foreach v,$(CXX_VARIANTS),$(eval $(call cxx_rules,$(s),$(v)))))

clean:
	rm -rf $(BUILD)
