/* Runs the AVR image in simavr (libsimavr, Debian's libsimavr-dev) as the host would drive it, and stamps
 * every valve pin edge and every timer-1 compare match (the tick boundary, as the OC1A pin shows it on the
 * board) with the simulated CPU cycle.
 *
 *   simbench ELF OUT N_TICKS TICK_US SPT [pressure|silence]
 *
 * The host side: HELLO (TICK_US, watchdog 50 ms, p_trip 400 kPa, safe bits LP, SPT), ARM, then for every
 * SAMPLES frame of tick k a VALVES command for tick k+3 (two ticks ahead of the running tick k+1) with bits
 * that change every tick, and a HEARTBEAT; bytes go in at most one per 12.5 us (1 Mbaud with gaps).
 * The last command opens HP. Then, "pressure" (the default): 4 ticks later the actuator channel (A1) is
 * raised to 4.9 V (above p_trip) inside a tick ("trip CYCLE"); "silence": the host stops sending after
 * that command ("quiet CYCLE" at its last byte) and the watchdog (50 ms) must act. Either way the safe
 * state's edge is stamped too.
 *
 * OUT gets one line an event: "boundary CYCLE", "edge CYCLE PIN VALUE", "trip CYCLE", "event CODE CYCLE"
 * (the device's EVENT frames), "samples TICK ROWS CH0 CH1 CH2" (a SAMPLES frame and its first row),
 * "quiet CYCLE", "ack",
 * "done". The inputs: A0 2.5 V, A1 0.6 V (then 4.9 V), A2 2.5 V.
 *
 * simavr 1.6 times UART0 without the U2X bit, at about 20 us a byte instead of the board's 10 us, so the
 * configurations run here keep each tick's SAMPLES frame well inside that (tick 5000 us with 5 rows, 2000 us
 * with 5 rows); at 1 ms ticks with 10 rows it would need twice the simulated link. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <avr_adc.h>
#include <avr_ioport.h>
#include <avr_timer.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>

#include "../src/cobs.h"
#include "../src/crc32.h"
#include "../src/proto.h"

#define F_CPU 16000000u
#define BYTE_CYCLES 200u

static avr_t *avr;
static FILE *out;
static uint8_t txq[1 << 16];
static uint32_t txq_head, txq_n;
static uint16_t host_seq;
static int armed, acked, tripped, done, silence, quiet;
static uint32_t n_ticks, tick_us, spt, commanded;
static avr_irq_t *uart_in, *adc_act;

static void host_send(uint8_t type, const uint8_t *payload, uint16_t len)
{
    uint8_t raw[PROTO_MAX_FRAME], wire[COBS_MAX_ENCODED(PROTO_MAX_FRAME) + 1];
    raw[0] = PROTO_VERSION;
    raw[1] = type;
    put_u16(raw + 2, host_seq++);
    put_u16(raw + 4, len);
    memcpy(raw + PROTO_HEADER, payload, len);
    put_u32(raw + PROTO_HEADER + len, crc32(raw, PROTO_HEADER + len));
    size_t n = cobs_encode(raw, PROTO_OVERHEAD + len, wire);
    wire[n++] = 0;
    for (size_t i = 0; i < n; i++)
        txq[(txq_head + txq_n++) % sizeof txq] = wire[i];
}

static avr_cycle_count_t pump(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)a;
    (void)param;
    if (txq_n) {
        avr_raise_irq(uart_in, txq[txq_head]);
        txq_head = (txq_head + 1) % sizeof txq;
        txq_n--;
        if (!txq_n && silence && commanded >= n_ticks && !quiet) {
            quiet = 1; /* the host's last byte, then nothing: the watchdog's turn */
            fprintf(out, "quiet %llu\n", (unsigned long long)when);
        }
    }
    return when + BYTE_CYCLES;
}

static avr_cycle_count_t trip(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)a;
    (void)param;
    fprintf(out, "trip %llu\n", (unsigned long long)when);
    avr_raise_irq(adc_act, 4900);
    tripped = 1;
    return 0;
}

static avr_cycle_count_t finish(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)a;
    (void)when;
    (void)param;
    done = 1;
    return 0;
}

static void on_frame(const uint8_t *raw, int n)
{
    if (n < (int)PROTO_OVERHEAD || crc32(raw, (size_t)n - 4) != get_u32(raw + n - 4))
        return;
    uint8_t type = raw[1];
    const uint8_t *p = raw + PROTO_HEADER;
    if (type == MSG_EVENT)
        fprintf(out, "event %u %llu\n", p[0], (unsigned long long)avr->cycle);
    if (type == MSG_SAMPLES && p[12] > 0) /* tick, rows, the first row's counts */
        fprintf(out, "samples %u %u %u %u %u\n", get_u32(p), p[12], get_u16(p + 13), get_u16(p + 15), get_u16(p + 17));
    if (type == MSG_HELLO_ACK && !acked) {
        acked = 1;
        fprintf(out, "ack\n");
        host_send(MSG_ARM, 0, 0);
        armed = 1;
    } else if (type == MSG_SAMPLES && armed && commanded >= n_ticks) {
        if (!silence)
            host_send(MSG_HEARTBEAT, 0, 0); /* the watchdog stays fed: only the overpressure trips */
    } else if (type == MSG_SAMPLES && armed) {
        static const uint8_t pattern[4] = {VALVE_HP, VALVE_LP, 0, VALVE_HP | VALVE_LP};
        uint32_t k = get_u32(p) + 3;
        uint8_t v[5];
        put_u32(v, k);
        v[4] = ++commanded == n_ticks ? VALVE_HP : pattern[k % 4]; /* HP open at the end: the safe state is an edge */
        host_send(MSG_VALVES, v, 5);
        host_send(MSG_HEARTBEAT, 0, 0);
        if (commanded == n_ticks) {
            avr_cycle_timer_t stop = silence ? 0 : trip;
            avr_cycle_count_t us = F_CPU / 1000000u;
            if (stop)
                avr_cycle_timer_register(avr, us * tick_us * 4 + 1234, stop, 0);
            avr_cycle_timer_register(avr, us * (tick_us * 8 + (silence ? 60000u : 0u)), finish, 0);
        }
    }
}

static void on_uart_byte(struct avr_irq_t *irq, uint32_t value, void *param)
{
    static uint8_t wire[512], raw[512];
    static uint16_t n;
    (void)irq;
    (void)param;
    if ((uint8_t)value != 0) {
        if (n < sizeof wire)
            wire[n++] = (uint8_t)value;
        return;
    }
    int m = cobs_decode(wire, n, raw);
    n = 0;
    if (m > 0)
        on_frame(raw, m);
}

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    fprintf(out, "edge %llu %d %u\n", (unsigned long long)avr->cycle, (int)(intptr_t)param, value & 1u);
}

static void on_compare(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    (void)param;
    fprintf(out, "boundary %llu\n", (unsigned long long)avr->cycle);
}

int main(int argc, char **argv)
{
    if (argc != 6 && argc != 7) {
        fprintf(stderr, "usage: simbench ELF OUT N_TICKS TICK_US SPT [pressure|silence]\n");
        return 2;
    }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "simbench: cannot read %s\n", argv[1]);
        return 2;
    }
    out = fopen(argv[2], "w");
    n_ticks = (uint32_t)atoi(argv[3]);
    tick_us = (uint32_t)atoi(argv[4]);
    spt = (uint32_t)atoi(argv[5]);
    silence = argc == 7 && strcmp(argv[6], "silence") == 0;
    if (!out || n_ticks < 1 || tick_us < 1000 || tick_us > 10000 || spt < 1) {
        fprintf(stderr, "simbench: bad arguments\n");
        return 2;
    }
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr) {
        fprintf(stderr, "simbench: simavr has no atmega2560\n");
        return 2;
    }
    avr_init(avr);
    avr->frequency = F_CPU;
    avr->avcc = avr->aref = 5000;
    avr_load_firmware(avr, &fw);
    avr->frequency = F_CPU;

    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart_byte, 0);
    for (intptr_t pin = 0; pin < 2; pin++)
        avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('A'), (int)pin), on_pin, (void *)pin);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_TIMER_GETIRQ('1'), TIMER_IRQ_OUT_COMP + AVR_TIMER_COMPA),
                            on_compare, 0);
    adc_act = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC1);
    avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0), 2500);
    avr_raise_irq(adc_act, 600); /* about 22 kPa */
    avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC2), 2500);

    uint8_t hello[10];
    put_u16(hello, (uint16_t)tick_us);
    put_u16(hello + 2, 50);
    put_u32(hello + 4, 400000);
    hello[8] = VALVE_LP;
    hello[9] = (uint8_t)spt;
    host_send(MSG_HELLO, hello, 10);
    avr_cycle_timer_register(avr, F_CPU / 500u, pump, 0); /* first byte 2 ms after reset */

    int state = cpu_Running;
    uint64_t limit = (uint64_t)F_CPU / 1000000u * tick_us * (n_ticks + 100u) + F_CPU;
    while (!done && state != cpu_Done && state != cpu_Crashed && avr->cycle < limit)
        state = avr_run(avr);
    fprintf(out, done ? "done\n" : "stopped %d\n", state);
    fclose(out);
    return done ? 0 : 1;
}
