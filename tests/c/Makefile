# C tests of the fricomp core, built from the real sources in three variants:
#   double   the default build
#   float    -DFC_USE_FLOAT (single precision, as on an MCU with an FPU)
#   asan     double under AddressSanitizer + UndefinedBehaviorSanitizer
# Every variant: -std=c99 -Wall -Wextra -Werror -pedantic. `make all` builds and runs all three.

CC      ?= cc
SRC_DIR := ../../csrc/fricomp
SOURCES := $(wildcard $(SRC_DIR)/*.c)
HEADERS := $(wildcard $(SRC_DIR)/*.h)
BUILD   := build
WARN    := -std=c99 -Wall -Wextra -Werror -pedantic
CFLAGS_COMMON := $(WARN) -O2 -g -I$(SRC_DIR)
SAN     := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer

VARIANTS := double float asan

.PHONY: all clean $(addprefix run-,$(VARIANTS))

all: $(addprefix run-,$(VARIANTS))

$(BUILD):
	mkdir -p $@

$(BUILD)/test_double: test_core.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -o $@ test_core.c $(SOURCES) -lm

$(BUILD)/test_float: test_core.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -DFC_USE_FLOAT -o $@ test_core.c $(SOURCES) -lm

$(BUILD)/test_asan: test_core.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -O1 $(SAN) -o $@ test_core.c $(SOURCES) -lm

# detect_leaks is off only because LeakSanitizer needs ptrace, which some
# containers forbid; the core never allocates, so there is nothing to leak.
run-double: $(BUILD)/test_double
	./$<
run-float: $(BUILD)/test_float
	./$<
run-asan: $(BUILD)/test_asan
	ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 ./$<

clean:
	rm -rf $(BUILD)

# Baseline compensators (tests/c/test_baselines.c), the same three variants.
all: $(addprefix run-baselines-,$(VARIANTS))
$(BUILD)/test_baselines_double: test_baselines.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -o $@ test_baselines.c $(SOURCES) -lm
$(BUILD)/test_baselines_float: test_baselines.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -DFC_USE_FLOAT -o $@ test_baselines.c $(SOURCES) -lm
$(BUILD)/test_baselines_asan: test_baselines.c $(SOURCES) $(HEADERS) | $(BUILD)
	$(CC) $(CFLAGS_COMMON) -O1 $(SAN) -o $@ test_baselines.c $(SOURCES) -lm
run-baselines-double: $(BUILD)/test_baselines_double
	./$<
run-baselines-float: $(BUILD)/test_baselines_float
	./$<
run-baselines-asan: $(BUILD)/test_baselines_asan
	ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 ./$<
.PHONY: $(addprefix run-baselines-,$(VARIANTS))
