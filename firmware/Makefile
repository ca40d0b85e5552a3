# The rig's firmware: the AVR image for the Arduino Mega 2560 and the host build the tests load with ctypes.
#   make            both, into build/
#   make avr        build/hea-fw.elf and .hex, and the flash/RAM report (avr-size)
#   make host       build/libhea_fw_host.so
#   make flash PORT=/dev/ttyACM0    avrdude through the board's bootloader
BUILD  ?= build
CORE   := src/device.c src/cobs.c src/crc32.c
HDRS   := $(wildcard src/*.h)
WARN   := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror

AVR_CC   ?= avr-gcc
AVR_MCU  := atmega2560
AVR_FLAGS := -mmcu=$(AVR_MCU) -DF_CPU=16000000UL -Os -ffunction-sections -fdata-sections -Wl,--gc-sections
HOST_CC  ?= gcc
HOST_FLAGS := -O2 -shared -fPIC -fvisibility=hidden
PORT     ?= /dev/ttyACM0
# board options, e.g. AVR_DEFS=-DLP_NORMALLY_OPEN=1 (README.md, Pins)
AVR_DEFS ?=

.PHONY: all avr host size flash clean simbench

all: avr host

avr: $(BUILD)/hea-fw.hex size

host: $(BUILD)/libhea_fw_host.so

$(BUILD):
	mkdir -p $@

$(BUILD)/hea-fw.elf: $(CORE) src/hal_avr.c $(HDRS) | $(BUILD)
	$(AVR_CC) $(WARN) $(AVR_FLAGS) $(AVR_DEFS) -o $@ $(CORE) src/hal_avr.c

$(BUILD)/hea-fw.hex: $(BUILD)/hea-fw.elf
	avr-objcopy -O ihex -R .eeprom $< $@

# flash = .text + .data; RAM = .data + .bss (the stack takes what is left of the 8 KiB)
size: $(BUILD)/hea-fw.elf
	avr-size --format=avr --mcu=$(AVR_MCU) $<

$(BUILD)/libhea_fw_host.so: $(CORE) src/hal_host.c $(HDRS) | $(BUILD)
	$(HOST_CC) $(WARN) $(HOST_FLAGS) -o $@ $(CORE) src/hal_host.c

flash: $(BUILD)/hea-fw.hex
	avrdude -p $(AVR_MCU) -c wiring -P $(PORT) -b 115200 -D -U flash:w:$<:i

clean:
	rm -rf $(BUILD)

# simavr harness for the edge-timing benchmark (perf/bench_firmware.py): needs libsimavr-dev
SIMAVR_INC ?= /usr/include/simavr
$(BUILD)/simbench: sim/simbench.c src/cobs.c src/crc32.c $(HDRS) | $(BUILD)
	$(HOST_CC) -std=gnu99 -O2 -Wall -Wextra -I$(SIMAVR_INC) -o $@ sim/simbench.c src/cobs.c src/crc32.c -lsimavr

simbench: $(BUILD)/simbench
