# The real-time loop: rt/build/fricomp_rt from rt/*.c and the unchanged core.
#
#   make -C rt                  build (with the simulated motor, port_sim.c)
#   make -C rt PORT=port_x.c    build around another port (any file implementing fc_port.h)
#   make -C rt check            run 2 s at 1 kHz on the simulated motor, must exit 0
#   make -C rt clean
#
# Only the loop file reads a clock, so only it gets -D_POSIX_C_SOURCE; the port,
# the parameter reader and the core are plain C99.

CC      ?= cc
CORE    := ../csrc/fricomp
BUILD   := build
PORT    ?= port_sim.c
CFLAGS  := -std=c99 -Wall -Wextra -Werror -O2 -I$(CORE) -I.
POSIX   := -D_POSIX_C_SOURCE=200809L
LDLIBS  := -lm

CORE_SRC := $(wildcard $(CORE)/*.c)
CORE_HDR := $(wildcard $(CORE)/*.h)
# rt/*.c: the loop, the parameter file and every port_*.c; only $(PORT) is linked
RT_SRC   := fricomp_rt.c params_json.c $(PORT)
CORE_OBJ := $(patsubst $(CORE)/%.c,$(BUILD)/core/%.o,$(CORE_SRC))
RT_OBJ   := $(patsubst %.c,$(BUILD)/%.o,$(RT_SRC))

.PHONY: all clean check

all: $(BUILD)/fricomp_rt

$(BUILD)/fricomp_rt: $(RT_OBJ) $(CORE_OBJ)
	$(CC) -o $@ $^ $(LDLIBS)

$(BUILD)/fricomp_rt.o: fricomp_rt.c fc_port.h params_json.h $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) $(POSIX) -c -o $@ $<

$(BUILD)/%.o: %.c fc_port.h params_json.h $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD)/core/%.o: $(CORE)/%.c $(CORE_HDR) | $(BUILD)
	$(CC) $(CFLAGS) -c -o $@ $<

$(BUILD):
	mkdir -p $(BUILD)/core

check: $(BUILD)/fricomp_rt
	./$(BUILD)/fricomp_rt --rate 1000 --seconds 2 --controller pi --reference step
	@echo "check: fricomp_rt ran 2 s at 1 kHz on the simulated motor and exited 0"

clean:
	rm -rf $(BUILD)
