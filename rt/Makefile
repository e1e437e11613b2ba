# The real-time loop: rt/build/fricomp_rt from rt/*.c and the unchanged core.
#
#   make -C rt                  build (with the simulated motor, port_sim.c)
#   make -C rt PORT=port_x.c    build around another port (any file implementing fc_port.h)
#   make -C rt faults           rt/build/fricomp_rt_faults: the loop on the fault-injecting port
#   make -C rt asan             both binaries under AddressSanitizer + UBSan, in build-asan/
#   make -C rt check            run 2 s at 1 kHz on the simulated motor, must exit 0 (no deadline policy)
#   make -C rt params-check     build/params_check: the parameter reader alone, under ASan + UBSan
#   make -C rt clean
#
# `make test` at the top runs tests/test_realtime.py on build/ and again on build-asan/.
# Only the loop file reads a clock, so only it gets -D_POSIX_C_SOURCE; the port,
# the supervisor and the core are plain C99 (port_faults.c, a test port, defines it
# itself for nanosleep; params_json.c for open/fstat/mkstemp).

CC      ?= cc
CORE    := ../csrc/fricomp
BUILD   := build
PORT    ?= port_sim.c
OPT     := -O2
SAN     :=
CFLAGS  := -std=c99 -Wall -Wextra -Werror $(OPT) $(SAN) -I$(CORE) -I.
POSIX   := -D_POSIX_C_SOURCE=200809L
LDLIBS  := -lm

CORE_SRC := $(wildcard $(CORE)/*.c)
CORE_HDR := $(wildcard $(CORE)/*.h)
RT_HDR   := fc_port.h params_json.h rt_safety.h
# rt/*.c: the loop, the parameter file, the supervisor and every port_*.c; one port is linked
LOOP_OBJ := $(BUILD)/fricomp_rt.o $(BUILD)/params_json.o $(BUILD)/rt_safety.o
CORE_OBJ := $(patsubst $(CORE)/%.c,$(BUILD)/core/%.o,$(CORE_SRC))
SANFLAGS := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer -g

.PHONY: all faults asan clean check params-check

all: $(BUILD)/fricomp_rt

faults: $(BUILD)/fricomp_rt_faults

$(BUILD)/fricomp_rt: $(LOOP_OBJ) $(BUILD)/$(PORT:.c=.o) $(CORE_OBJ)
	$(CC) $(SAN) -o $@ $^ $(LDLIBS)

$(BUILD)/fricomp_rt_faults: $(LOOP_OBJ) $(BUILD)/port_faults.o $(CORE_OBJ)
	$(CC) $(SAN) -o $@ $^ $(LDLIBS)

$(BUILD)/fricomp_rt.o: fricomp_rt.c $(RT_HDR) $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) $(POSIX) -c -o $@ $<

# port_faults.c includes port_sim.c (the simulated motor under other names)
$(BUILD)/port_faults.o: port_faults.c port_sim.c $(RT_HDR) $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD)/%.o: %.c $(RT_HDR) $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD)/params_json.o: third_party/jsmn/jsmn.h

$(BUILD)/core/%.o: $(CORE)/%.c $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD):
	mkdir -p $(BUILD)/core

asan:
	$(MAKE) BUILD=build-asan OPT=-O1 SAN="$(SANFLAGS)" PORT=port_sim.c build-asan/fricomp_rt build-asan/fricomp_rt_faults

# a build smoke: the deadline-miss policy is off, so that a loaded machine does not fail it
check: $(BUILD)/fricomp_rt
	./$(BUILD)/fricomp_rt --rate 1000 --seconds 2 --controller pi --reference step --max-misses 0 --max-miss-ratio 1
	@echo "check: fricomp_rt ran 2 s at 1 kHz on the simulated motor and exited 0"

# the parameter reader alone (tests/test_params_file.py compares it with Python's on mutated files)
$(BUILD)/params_check: params_check.c params_json.c params_json.h third_party/jsmn/jsmn.h $(CORE_SRC) $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -O1 $(SANFLAGS) -o $@ params_check.c params_json.c $(CORE_SRC) $(LDLIBS)

params-check: $(BUILD)/params_check

clean:
	rm -rf $(BUILD) build-asan
