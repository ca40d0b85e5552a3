/* The hardware layer on a PC, built as a shared library for the tests (ctypes) and the benchmark.
 *
 * Two clocks. Simulated (the default): time moves only in fw_advance_us(), which runs the tick and sample
 * "interrupts" at their exact scheduled times, in order, with the main loop (dev_poll) after each, so a
 * test is deterministic. Real (fw_realtime_run): the same schedule on CLOCK_MONOTONIC, the interrupts run
 * when a busy loop sees their time has come, and each valve edge is stamped with the clock, which measures
 * the edge's delay behind its tick boundary on this machine.
 *
 * Bytes written with fw_write() reach the core at once (no baud-rate delay); the device's output collects
 * in a transmit buffer of settable size (fw_set_tx_capacity: a full UART queue) and is read by fw_read(). */
#define _POSIX_C_SOURCE 199309L
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "cobs.h"
#include "crc32.h"
#include "device.h"
#include "hal.h"
#include "proto.h"

#define EXPORT __attribute__((visibility("default")))
#define TX_SIZE 65536u
#define MAX_EDGES 16384u
#define NEVER UINT64_MAX

static int realtime;
static uint64_t sim_us;    /* simulated clock */
static uint64_t origin_ns; /* real clock's zero */

static uint16_t tick_us = 5000;
static uint8_t spt = 5;
static uint64_t tick0_us; /* start of tick 0 of the running schedule */
static uint64_t ticks;    /* boundaries since then */
static uint8_t row;       /* next sample row within the tick */
static uint16_t adc[N_CHANNELS];
#define MAX_ROWS 256u
static uint16_t rows[MAX_ROWS][N_CHANNELS]; /* queued rows, taken before adc[] (fw_queue_rows) */
static uint32_t rows_next, rows_n;

static uint8_t pins;
static uint8_t tx[TX_SIZE];
static uint32_t tx_head, tx_n, tx_cap = TX_SIZE - 1;

typedef struct {
    uint64_t t_ns;     /* when the pins changed */
    uint64_t sched_ns; /* the tick boundary it belongs to, when it was written at one (else 0) */
    uint8_t bits;
} edge_t;
static edge_t edges[MAX_EDGES];
static uint32_t n_edges;
static uint64_t boundary_sched_ns; /* set while the tick interrupt writes the pins */

static uint64_t real_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static uint64_t now_ns(void) { return realtime ? real_ns() - origin_ns : sim_us * 1000u; }
static uint64_t now_us(void) { return now_ns() / 1000u; }

/* ---- hal.h -------------------------------------------------------------------------------------------- */

void hal_set_valves(uint8_t bits)
{
    if (bits == pins)
        return;
    pins = bits;
    if (n_edges < MAX_EDGES) {
        edges[n_edges].t_ns = now_ns();
        edges[n_edges].sched_ns = boundary_sched_ns;
        edges[n_edges].bits = bits;
        n_edges++;
    }
}

uint32_t hal_micros(void) { return (uint32_t)now_us(); }
uint8_t hal_irq_save(void) { return 0; } /* the "interrupts" run between main-loop calls, never inside */
void hal_irq_restore(uint8_t saved) { (void)saved; }
uint16_t hal_tx_space(void) { return (uint16_t)(tx_cap - tx_n > 0xFFFFu ? 0xFFFFu : tx_cap - tx_n); }
uint16_t hal_min_sample_period_us(void) { return 1; }

void hal_tx_write(const uint8_t *p, uint16_t n)
{
    for (uint16_t i = 0; i < n; i++)
        tx[(tx_head + tx_n++) % TX_SIZE] = p[i];
}

void hal_timer_start(uint16_t tick, uint8_t samples_per_tick)
{
    tick_us = tick;
    spt = samples_per_tick;
    tick0_us = now_us();
    ticks = 0;
    row = 0; /* the tick's first row is due now: taken by the scheduler, after the caller is done */
}

/* ---- the scheduler ------------------------------------------------------------------------------------- */

static uint64_t next_boundary(void) { return tick0_us + (ticks + 1) * tick_us; }

static uint64_t next_row(void)
{
    return row < spt ? tick0_us + ticks * tick_us + (uint64_t)row * tick_us / spt : NEVER;
}

static void sample(void)
{
    if (rows_next < rows_n)
        dev_sample_isr(rows[rows_next++]);
    else
        dev_sample_isr(adc);
}

/* The tick interrupt as hal_avr.c has it: the pins first, then the core. The tick's first row is a
 * separate event at the same time (on the board: an ADC conversion started there, done 80 us later). */
static void tick_interrupt(void)
{
    uint64_t boundary = next_boundary();
    boundary_sched_ns = boundary * 1000u;
    hal_set_valves(dev_next_bits);
    boundary_sched_ns = 0;
    ticks++;
    row = 0;
    dev_tick_isr((uint32_t)boundary);
}

/* Runs the interrupt due first: a row due before `before`, or a boundary due at or before it; returns 1 if
 * one ran. A row due exactly at `before` waits, so a tick's rows all belong to the next call. */
static int fire_due(uint64_t before)
{
    uint64_t tb = next_boundary(), tr = next_row();
    if (tr < tb && tr < before) {
        row++;
        sample();
        return 1;
    }
    if (tr >= tb && tb <= before) {
        tick_interrupt();
        return 1;
    }
    return 0;
}

/* ---- the library's interface ------------------------------------------------------------------------- */

EXPORT void fw_power_up(void)
{
    realtime = 0;
    sim_us = 0;
    memset(adc, 0, sizeof adc);
    tx_head = tx_n = 0;
    rows_n = rows_next = 0;
    tx_cap = TX_SIZE - 1;
    n_edges = 0;
    pins = 0;
    hal_set_valves(VALVE_LP); /* the reset default, before anything else */
    n_edges = 0;
    dev_init();
    dev_poll(); /* the main loop's first pass: EVENT 7 goes out */
}

EXPORT void fw_set_adc(uint8_t ch, uint16_t counts)
{
    if (ch < N_CHANNELS)
        adc[ch] = counts;
}

/* The next n rows to sample (n x 3 counts, row-major), before the constant fw_set_adc values; replaces rows
 * still queued. */
EXPORT void fw_queue_rows(const uint16_t *counts, uint32_t n)
{
    rows_n = n < MAX_ROWS ? n : MAX_ROWS;
    rows_next = 0;
    memcpy(rows, counts, rows_n * sizeof rows[0]);
}

EXPORT void fw_write(const uint8_t *p, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++)
        dev_rx_byte(p[i]);
    dev_poll();
}

EXPORT uint32_t fw_read(uint8_t *p, uint32_t max)
{
    uint32_t n = tx_n < max ? tx_n : max;
    for (uint32_t i = 0; i < n; i++)
        p[i] = tx[(tx_head + i) % TX_SIZE];
    tx_head = (tx_head + n) % TX_SIZE;
    tx_n -= n;
    return n;
}

EXPORT void fw_set_tx_capacity(uint32_t n) { tx_cap = n < TX_SIZE - 1 ? n : TX_SIZE - 1; }

static void advance(uint64_t dt_us, int main_loop)
{
    uint64_t end = sim_us + dt_us;
    for (;;) {
        uint64_t t = next_row() < next_boundary() ? next_row() : next_boundary();
        if (t > end)
            break;
        sim_us = t;
        if (!fire_due(end))
            break;
        if (main_loop)
            dev_poll();
    }
    sim_us = end;
    if (main_loop)
        dev_poll();
}

/* Simulated clock: moves time on by dt_us, running every interrupt due on the way at its own time, and the
 * main loop after each. */
EXPORT void fw_advance_us(uint64_t dt_us) { advance(dt_us, 1); }

/* The same with the main loop stalled (a long frame, a slow handler): only the interrupts run. */
EXPORT void fw_stall_us(uint64_t dt_us) { advance(dt_us, 0); }

EXPORT uint64_t fw_now_us(void) { return now_us(); }
EXPORT uint64_t fw_next_boundary_us(void) { return next_boundary(); }
EXPORT uint8_t fw_valves(void) { return pins; }
EXPORT uint8_t fw_status(void) { return dev_status(); }
EXPORT uint32_t fw_tick(void) { return dev_tick(); }
EXPORT uint16_t fw_tick_us(void) { return dev_config()->tick_us; }
EXPORT uint8_t fw_samples_per_tick(void) { return dev_config()->samples_per_tick; }
EXPORT uint8_t fw_queue_depth(void) { return dev_queue_depth(); }
EXPORT void fw_counters(uint32_t out[7]) { memcpy(out, dev_counters(), 7 * sizeof(uint32_t)); }
EXPORT const char *fw_version(void) { return FW_VERSION; }

/* Valve edges since the last call: times (ns), the boundary each was written at (0: not at a boundary,
 * e.g. entering the safe state) and the new bits. */
EXPORT uint32_t fw_edges(uint64_t *t_ns, uint64_t *sched_ns, uint8_t *bits, uint32_t max)
{
    uint32_t n = n_edges < max ? n_edges : max;
    for (uint32_t i = 0; i < n; i++) {
        t_ns[i] = edges[i].t_ns;
        sched_ns[i] = edges[i].sched_ns;
        bits[i] = edges[i].bits;
    }
    memmove(edges, edges + n, (n_edges - n) * sizeof edges[0]);
    n_edges -= n;
    return n;
}

/* Real clock: the host's bytes bytes[offsets[k] .. offsets[k+1]) are written right after tick boundary k
 * (k = 0: at the start, before any tick; a HELLO there restarts the schedule), for n_ticks ticks, with a
 * busy loop running the interrupts and the main loop. The output is drained and dropped. Edges are kept for
 * fw_edges(). */
EXPORT void fw_realtime_run(uint32_t n_ticks, const uint8_t *bytes, const uint32_t *offsets)
{
    static uint8_t sink[4096];
    realtime = 1;
    origin_ns = real_ns() - sim_us * 1000u;
    n_edges = 0;
    fw_write(bytes, offsets[1] - offsets[0]);
    uint64_t start_ticks = ticks;
    while (ticks - start_ticks < n_ticks) {
        uint64_t before = ticks;
        if (fire_due(now_us() + 1) && ticks != before) {
            uint32_t k = (uint32_t)(ticks - start_ticks);
            if (k < n_ticks)
                fw_write(bytes + offsets[k], offsets[k + 1] - offsets[k]);
        }
        dev_poll();
        while (fw_read(sink, sizeof sink))
            ;
    }
    sim_us = now_us();
    realtime = 0;
}

/* The framing primitives, for the tests against zlib.crc32 and the cobs package. */
EXPORT uint32_t fw_crc32(const uint8_t *p, uint32_t n) { return crc32(p, n); }
EXPORT uint32_t fw_cobs_encode(const uint8_t *src, uint32_t n, uint8_t *dst) { return (uint32_t)cobs_encode(src, n, dst); }
EXPORT int fw_cobs_decode(const uint8_t *src, uint32_t n, uint8_t *dst) { return cobs_decode(src, n, dst); }
