# The firmware build of the core on a Cortex-M4F, run on QEMU's emulation of one.
#
#   make -C firmware test     build for the target and the host (both -DFC_USE_FLOAT),
#                             run the recorded closed loop on QEMU (mps2-an386, Cortex-M4
#                             with FPU, output through semihosting) and on the host, and
#                             compare the torques (compare.py says what must match)
#   make -C firmware check-tools   exit 0 when arm-none-eabi-gcc, newlib and qemu-system-arm are there
#   make -C firmware sizes    `size` of the linked firmware and of the core objects in it
#
# Debian 12: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm

ARM_CC   ?= arm-none-eabi-gcc
ARM_SIZE ?= arm-none-eabi-size
ARM_NM   ?= arm-none-eabi-nm
QEMU     ?= qemu-system-arm
CC       ?= cc
CORE     := ../csrc/fricomp
BUILD    := build
CORE_SRC := $(wildcard $(CORE)/*.c)
HEADERS  := $(wildcard $(CORE)/*.h) stack_paint.h

# the firmware's flags; bench/bench_footprint.py reads them from here (`make -s print-flags`)
ARCH   := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
# -ffp-contract=off on both sides: a fused multiply-add (vfma on the M4, FMA on a host
# that has it) rounds once instead of twice and would change the last bit.
COMMON := -std=c99 -Wall -Wextra -Werror -Os -ffp-contract=off -ffunction-sections -fdata-sections \
          -DFC_USE_FLOAT -I$(CORE)
TARGET_CFLAGS := $(ARCH) $(COMMON) -DFC_TARGET -g
TARGET_LDFLAGS := -T mps2_an386.ld -nostartfiles --specs=rdimon.specs -Wl,--gc-sections
QEMU_RUN := $(QEMU) -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none \
            -semihosting-config enable=on,target=native -kernel
QEMU_TIMEOUT ?= 300

# Two variants of the same program, each built for the target and for the host:
#   libm  the core as shipped, each side with its own C library (newlib / glibc), plus
#         a probe of expf on 20 000 arguments
#   ref   the core compiled with -include refmath.h: expf is refmath.c's, the same code on both
#         sides): what is left is the core's own float arithmetic and the compilers
VARIANTS := libm ref
DEFS_libm := -DPROBE_EXPF=20000
DEFS_ref  := -include refmath.h
SRC_libm  :=
SRC_ref   := refmath.c

.PHONY: all test check-tools sizes print-flags clean

all: $(foreach v,$(VARIANTS),$(BUILD)/$(v)/closed_loop.elf $(BUILD)/$(v)/closed_loop_host)

print-flags:
	@echo $(ARCH) $(COMMON)

check-tools:
	@command -v $(ARM_CC) >/dev/null && command -v $(QEMU) >/dev/null && \
	  test -f "$$($(ARM_CC) $(ARCH) -print-file-name=librdimon.a)"

define variant_rules
$(1)_OBJ := $$(patsubst $$(CORE)/%.c,$$(BUILD)/$(1)/core/%.o,$$(CORE_SRC)) \
            $$(patsubst %.c,$$(BUILD)/$(1)/%.o,closed_loop.c startup_m4.c $$(SRC_$(1)))
$$(BUILD)/$(1)/core/%.o: $$(CORE)/%.c $$(HEADERS) refmath.h
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(TARGET_CFLAGS) $$(DEFS_$(1)) -fstack-usage -c -o $$@ $$<
$$(BUILD)/$(1)/%.o: %.c $$(HEADERS)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(TARGET_CFLAGS) $$(DEFS_$(1)) -c -o $$@ $$<
$$(BUILD)/$(1)/closed_loop.elf: $$($(1)_OBJ) mps2_an386.ld
	$$(ARM_CC) $$(ARCH) $$(TARGET_LDFLAGS) -Wl,-Map=$$(BUILD)/$(1)/closed_loop.map -o $$@ $$($(1)_OBJ) -lm
$$(BUILD)/$(1)/closed_loop_host: closed_loop.c $$(SRC_$(1)) $$(CORE_SRC) $$(HEADERS)
	@mkdir -p $$(@D)
	$$(CC) $$(COMMON) $$(DEFS_$(1)) -o $$@ closed_loop.c $$(SRC_$(1)) $$(CORE_SRC) -lm
$$(BUILD)/$(1)/target.out: $$(BUILD)/$(1)/closed_loop.elf
	timeout $$(QEMU_TIMEOUT) $$(QEMU_RUN) $$< > $$@.tmp; st=$$$$?; \
	  if [ $$$$st -ne 0 ]; then tail -5 $$@.tmp; echo "target-test: QEMU run of $$< exited $$$$st"; exit 1; fi
	mv $$@.tmp $$@
$$(BUILD)/$(1)/host.out: $$(BUILD)/$(1)/closed_loop_host
	./$$< > $$@.tmp && mv $$@.tmp $$@
endef
$(foreach v,$(VARIANTS),$(eval $(call variant_rules,$(v))))

# the controller alone, as a firmware links it (target only; bench/bench_footprint.py)
$(BUILD)/controller_only.elf: $(BUILD)/libm/controller_only.o $(BUILD)/libm/startup_m4.o $(filter $(BUILD)/libm/core/%,$(libm_OBJ)) mps2_an386.ld
	$(ARM_CC) $(ARCH) $(TARGET_LDFLAGS) -Wl,-Map=$(BUILD)/controller_only.map -o $@ \
	  $(BUILD)/libm/controller_only.o $(BUILD)/libm/startup_m4.o $(filter $(BUILD)/libm/core/%,$(libm_OBJ)) -lm

# the same link with the core built -DFC_NO_FIELD_TEXT (no validator field names or rules in
# flash: what a target that prints nothing ships); linked only, for its size and symbols
NOTEXT_OBJ := $(patsubst $(CORE)/%.c,$(BUILD)/notext/core/%.o,$(CORE_SRC))
$(BUILD)/notext/core/%.o: $(CORE)/%.c $(HEADERS)
	@mkdir -p $(@D)
	$(ARM_CC) $(TARGET_CFLAGS) -DFC_NO_FIELD_TEXT -c -o $@ $<
$(BUILD)/controller_only_notext.elf: $(BUILD)/libm/controller_only.o $(BUILD)/libm/startup_m4.o $(NOTEXT_OBJ) mps2_an386.ld
	$(ARM_CC) $(ARCH) $(TARGET_LDFLAGS) -Wl,-Map=$(BUILD)/controller_only_notext.map -o $@ \
	  $(BUILD)/libm/controller_only.o $(BUILD)/libm/startup_m4.o $(NOTEXT_OBJ) -lm
$(BUILD)/controller_only.out: $(BUILD)/controller_only.elf
	timeout $(QEMU_TIMEOUT) $(QEMU_RUN) $< > $@.tmp; st=$$?; \
	  if [ $$st -ne 0 ]; then tail -5 $@.tmp; echo "target-test: QEMU run of $< exited $$st"; exit 1; fi
	mv $@.tmp $@

# The controller does not know the plant (issue 8): its firmware link holds no code of the
# simulator's models. Fails on any fc_plant/fc_friction/fc_sim/fc_env/fc_sensor symbol in it.
SIM_SYMBOLS := ' fc_(plant|friction|sim|env|sensor)_'
$(BUILD)/%.symbols: $(BUILD)/%.elf
	@$(ARM_NM) $< > $@.tmp
	@if grep -E $(SIM_SYMBOLS) $@.tmp; then \
	  echo "target-test: the controller-only firmware $< links the simulator's code above"; rm -f $@.tmp; exit 1; fi
	@mv $@.tmp $@
	@echo "target-test: $(notdir $<): no fc_plant/fc_friction/fc_sim/fc_env/fc_sensor symbol in the link"

# The float core on a single-precision FPU does no double arithmetic: no fc_ function of the controller-only
# link calls (or tail-calls) a software double routine of libgcc (__aeabi_d*, the conversions to and from
# double, and the float-to-int64 ones, which libgcc does through double) or a double libm function.
# The test's own printf (newlib) does, and is not the core's.
DOUBLE_CALLS := [ \t](bl|b|b\.w)[ \t]+[0-9a-f]+ <(__aeabi_(d[a-z0-9]+|f2d|u?i2d|u?l2d|f2u?lz)|exp|log|pow|sqrt|floor|ceil|sin|cos|tanh|expm1|fabs)>
ARM_OBJDUMP ?= arm-none-eabi-objdump
$(BUILD)/%.nodouble: $(BUILD)/%.elf
	@$(ARM_OBJDUMP) -d $< | awk -v re='$(DOUBLE_CALLS)' \
	  '/^[0-9a-f]+ <[^>]+>:$$/ { fn = $$2; next } fn ~ /^<fc_/ && $$0 ~ re { print fn, $$0 }' > $@.tmp
	@if [ -s $@.tmp ]; then cat $@.tmp; \
	  echo "target-test: the core's functions above in $< call software double-precision code"; rm -f $@.tmp; exit 1; fi
	@mv $@.tmp $@
	@echo "target-test: $(notdir $<): no fc_ function calls a double-precision routine"

test: $(foreach v,$(VARIANTS),$(BUILD)/$(v)/target.out $(BUILD)/$(v)/host.out) $(BUILD)/controller_only.out \
      $(BUILD)/controller_only.symbols $(BUILD)/controller_only_notext.symbols \
      $(BUILD)/controller_only.nodouble $(BUILD)/controller_only_notext.nodouble
	python3 compare.py $(BUILD)

sizes: $(BUILD)/libm/closed_loop.elf
	$(ARM_SIZE) $(BUILD)/libm/closed_loop.elf
	$(ARM_SIZE) -t $(filter $(BUILD)/libm/core/%,$(libm_OBJ))

clean:
	rm -rf $(BUILD)
