/* The device core (protocol version 1, docs/rig/protocol.md). Decisions the spec leaves open, shared with
 * the host side (rig/protocol.py, rig/device.py):
 * - HELLO passes the sequence check (it resets both counters); empty frames (00 00) are idle fill; a run
 *   of more than COBS_MAX_ENCODED(250) bytes without a delimiter is one malformed frame.
 * - HELLO enters the safe state (queue flushed, not armed, no EVENT: HELLO_ACK answers) and restarts the
 *   running tick, same number, at the moment it is handled, with the new tick length (the rows taken so
 *   far in that tick are dropped). A HELLO outside the spec's ranges is ignored (no HELLO_ACK).
 * - Without a HELLO the power-up defaults hold (p_trip 400 kPa).
 * - The watchdog runs while armed (EVENT 1 once, value: microseconds since the last valid host frame); the
 *   trip bits of the status stay set until the next ARM.
 * - SAMPLES.valves are the bits applied at the tick's start; entering the safe state within the tick shows
 *   in its status bits (and the EVENT), the safe bits in the next tick's valves.
 * - EVENT 4/5 carry the command's tick, or -1 if it does not fit an i32.
 * - A frame that does not fit the transmit queue is dropped but still takes its sequence number, so the
 *   host counts it as lost. */
#include "device.h"

#include <string.h>

#include "cobs.h"
#include "crc32.h"
#include "hal.h"
#include "proto.h"

/* The reference bench's channels: SI value = counts * num / den + offset, exactly (the 10-bit ADC at 5 V).
 * Pressure transducers 0-10 bar, 0.5-4.5 V: p = (c/1023*5 - 0.5)/4 * 1e6 Pa = c*1250000/1023 - 125000.
 * Load cell amplifier 0-5 V for -10..+10 N: F = c*20/1023 - 10. */
typedef struct {
    int32_t num, den, offset;
} channel_t;
static const channel_t channels[N_CHANNELS] = {
    {1250000, 1023, -125000}, /* 0: supply pressure, Pa */
    {1250000, 1023, -125000}, /* 1: actuator pressure, Pa */
    {20, 1023, -10},          /* 2: load cell, N */
};
#define CH_ACTUATOR 1

static const dev_config_t defaults = {5000, 50, 400000u, VALVE_LP, 5};

#define MAX_WIRE COBS_MAX_ENCODED(PROTO_MAX_FRAME)
#define N_EVENTS 8u

typedef struct {
    uint32_t tick, t_us;
    uint8_t valves; /* applied at the tick's start */
    uint8_t status, n;
    uint16_t rows[MAX_SAMPLES_PER_TICK][N_CHANNELS];
} tick_buf_t;

typedef struct {
    uint32_t tick;
    uint8_t bits;
} command_t;

typedef struct {
    uint8_t code;
    uint32_t tick;
    int32_t value;
} event_t;

volatile uint8_t dev_next_bits;

static dev_config_t cfg;
static dev_counters_t counters;

/* shared with the interrupts */
static volatile uint8_t status;
static volatile uint8_t applied;       /* bits on the pins */
static volatile uint8_t next_from_cmd; /* dev_next_bits holds a queued command (it counts in the depth) */
static volatile uint32_t cur_tick;
static volatile uint8_t done_pending; /* the finished tick's buffer waits for dev_poll */
static volatile uint16_t last_actuator;
static uint16_t trip_counts; /* an actuator sample above this is above p_trip */
static tick_buf_t bufs[2];
static tick_buf_t *volatile cur_buf;
static tick_buf_t *volatile done_buf;
static event_t events[N_EVENTS];
static volatile uint8_t ev_head, ev_n;

/* main loop only */
static command_t queue[QUEUE_DEPTH]; /* sorted by tick, all after the running tick */
static uint8_t q_n;
static uint16_t rx_expected, tx_seq;
static uint32_t last_rx_us;
static uint8_t rx_wire[MAX_WIRE];
static uint16_t rx_n;
static uint8_t rx_overflow;

/* Call with interrupts off (or from an interrupt). The main loop sends the queued events after each frame
 * it handles and on every pass, so the queue holds at most a frame's or an interrupt's few events. */
static void push_event(uint8_t code, int32_t value)
{
    if (ev_n < N_EVENTS) {
        uint8_t i = (uint8_t)((unsigned)(ev_head + ev_n) % N_EVENTS);
        events[i].code = code;
        events[i].tick = cur_tick;
        events[i].value = value;
        ev_n++;
    }
}

static int32_t to_si(uint8_t ch, uint16_t c)
{
    const channel_t *k = &channels[ch];
    return (int32_t)(((int64_t)c * k->num + k->den / 2) / k->den) + k->offset;
}

/* The largest count whose value is not above limit: c*num/den + offset <= limit <=> c <= (limit-offset)*den/num. */
static uint16_t counts_at_most(uint8_t ch, uint32_t limit)
{
    const channel_t *k = &channels[ch];
    uint64_t c = (uint64_t)((int64_t)limit - k->offset) * (uint64_t)k->den / (uint64_t)k->num;
    return c > 0xFFFFu ? 0xFFFFu : (uint16_t)c;
}

/* The safe state, from either context: pins first, then the bookkeeping. The queue itself belongs to the
 * main loop, which flushes it when it next looks (refill). */
static void enter_safe_locked(uint8_t reason, uint8_t code, int32_t value)
{
    hal_set_valves(cfg.safe_bits);
    applied = cfg.safe_bits;
    dev_next_bits = cfg.safe_bits;
    next_from_cmd = 0;
    uint8_t already = status & reason;
    status = (uint8_t)((status & ~ST_ARMED) | ST_SAFE | reason);
    if (code && !(reason && already && code == EV_OVERPRESSURE))
        push_event(code, value);
}

static void enter_safe(uint8_t reason, uint8_t code, int32_t value)
{
    uint8_t s = hal_irq_save();
    enter_safe_locked(reason, code, value);
    hal_irq_restore(s);
}

/* Moves the command for the tick after the running one from the queue to dev_next_bits. Commands whose tick
 * has passed unapplied (the main loop fell behind: an overrun, counted) still set the valves, one tick late. */
static void refill_locked(void)
{
    if (status & ST_SAFE) {
        q_n = 0;
    } else if (!next_from_cmd) {
        uint8_t k = 0;
        while (k < q_n && (int32_t)(queue[k].tick - cur_tick) <= 1) {
            dev_next_bits = queue[k].bits;
            if (queue[k].tick - cur_tick == 1)
                next_from_cmd = 1;
            k++;
        }
        if (k) {
            q_n = (uint8_t)(q_n - k);
            memmove(queue, queue + k, (size_t)q_n * sizeof queue[0]);
        }
    }
}

static void refill(void)
{
    uint8_t s = hal_irq_save();
    refill_locked();
    hal_irq_restore(s);
}

/* ---- transmit ---------------------------------------------------------------------------------------- */

static uint8_t tx_raw[PROTO_MAX_FRAME];
static uint8_t tx_wire[MAX_WIRE + 1];

static uint8_t *payload_start(void) { return tx_raw + PROTO_HEADER; }

static void send(uint8_t type, uint8_t len)
{
    tx_raw[0] = PROTO_VERSION;
    tx_raw[1] = type;
    put_u16(tx_raw + 2, tx_seq++);
    put_u16(tx_raw + 4, len);
    uint16_t body = (uint16_t)(PROTO_HEADER + len);
    put_u32(tx_raw + body, crc32(tx_raw, body));
    uint16_t n = (uint16_t)cobs_encode(tx_raw, body + 4u, tx_wire);
    tx_wire[n++] = 0;
    if (hal_tx_space() >= n)
        hal_tx_write(tx_wire, n);
}

static void send_event(const event_t *e)
{
    uint8_t *p = payload_start();
    p[0] = e->code;
    put_u32(p + 1, e->tick);
    put_u32(p + 5, (uint32_t)e->value);
    send(MSG_EVENT, 9);
}

static void send_samples(const tick_buf_t *b)
{
    uint8_t *p = payload_start();
    p = put_u32(p, b->tick);
    p = put_u32(p, b->t_us);
    p = put_u16(p, (uint16_t)(cfg.tick_us / cfg.samples_per_tick));
    *p++ = b->valves;
    *p++ = b->status;
    *p++ = b->n;
    for (uint8_t i = 0; i < b->n; i++)
        for (uint8_t ch = 0; ch < N_CHANNELS; ch++)
            p = put_u16(p, b->rows[i][ch]);
    send(MSG_SAMPLES, (uint8_t)(SAMPLES_HEAD + 6u * b->n));
}

static void send_hello_ack(void)
{
    uint8_t *p = payload_start(), *start = p;
    *p++ = PROTO_VERSION;
    memset(p, 0, 16);
    memcpy(p, FW_VERSION, sizeof FW_VERSION - 1);
    p += 16;
    p = put_u16(p, cfg.tick_us);
    p = put_u16(p, cfg.watchdog_ms);
    p = put_u32(p, cfg.p_trip_Pa);
    *p++ = cfg.safe_bits;
    *p++ = cfg.samples_per_tick;
    *p++ = N_CHANNELS;
    for (uint8_t ch = 0; ch < N_CHANNELS; ch++) {
        float gain = (float)channels[ch].num / (float)channels[ch].den, offset = (float)channels[ch].offset;
        uint32_t g, o;
        memcpy(&g, &gain, 4);
        memcpy(&o, &offset, 4);
        *p++ = ch;
        p = put_u32(p, g);
        p = put_u32(p, o);
    }
    send(MSG_HELLO_ACK, (uint8_t)(p - start));
}

static void flush_events(void)
{
    while (ev_n) {
        event_t e;
        uint8_t s = hal_irq_save();
        e = events[ev_head];
        ev_head = (uint8_t)((ev_head + 1u) % N_EVENTS);
        ev_n--;
        hal_irq_restore(s);
        send_event(&e);
    }
}

static void send_counters(void)
{
    uint8_t *p = payload_start();
    const uint32_t *c = &counters.crc;
    for (uint8_t i = 0; i < 7; i++)
        p = put_u32(p, c[i]);
    send(MSG_COUNTERS, 28);
}

/* ---- ticks and samples (interrupt context) ------------------------------------------------------------ */

static void start_tick_locked(uint32_t tick, uint32_t t_us)
{
    cur_buf->valves = applied;
    cur_buf->tick = tick;
    cur_buf->t_us = t_us;
    cur_buf->n = 0;
    cur_tick = tick;
}

void dev_tick_isr(uint32_t boundary_us)
{
    tick_buf_t *ended = cur_buf;
    ended->status = status;
    applied = dev_next_bits;
    next_from_cmd = 0;
    if (done_pending)
        counters.overruns++; /* the last tick's SAMPLES were never sent: replaced by this one's */
    done_buf = ended;
    done_pending = 1;
    cur_buf = ended == &bufs[0] ? &bufs[1] : &bufs[0];
    start_tick_locked(cur_tick + 1, boundary_us);
}

void dev_sample_isr(const uint16_t counts[N_CHANNELS])
{
    tick_buf_t *b = cur_buf;
    if (b->n < cfg.samples_per_tick) {
        for (uint8_t ch = 0; ch < N_CHANNELS; ch++)
            b->rows[b->n][ch] = counts[ch];
        b->n++;
    }
    last_actuator = counts[CH_ACTUATOR];
    if (counts[CH_ACTUATOR] > trip_counts)
        enter_safe_locked(ST_OVERPRESSURE, EV_OVERPRESSURE, to_si(CH_ACTUATOR, counts[CH_ACTUATOR]));
}

/* ---- messages (main loop) ------------------------------------------------------------------------------ */

static uint8_t hello_valid(const dev_config_t *c)
{
    return c->tick_us >= 1000 && c->tick_us <= 10000 && c->watchdog_ms >= 1 && c->safe_bits <= VALVE_MASK &&
           c->samples_per_tick >= 1 && c->samples_per_tick <= MAX_SAMPLES_PER_TICK &&
           (uint32_t)c->samples_per_tick * hal_min_sample_period_us() <= c->tick_us;
}

static void on_hello(const uint8_t *p)
{
    dev_config_t want = {get_u16(p), get_u16(p + 2), get_u32(p + 4), p[8], p[9]};
    if (!hello_valid(&want))
        return;
    uint8_t s = hal_irq_save();
    cfg = want;
    trip_counts = counts_at_most(CH_ACTUATOR, cfg.p_trip_Pa);
    enter_safe_locked(0, 0, 0);
    q_n = 0;
    start_tick_locked(cur_tick, hal_micros());
    hal_timer_start(cfg.tick_us, cfg.samples_per_tick);
    hal_irq_restore(s);
    tx_seq = 0;
    send_hello_ack();
}

static void on_arm(void)
{
    uint8_t s = hal_irq_save();
    uint16_t c = last_actuator;
    if (c > trip_counts) {
        push_event(EV_ARM_REFUSED, to_si(CH_ACTUATOR, c));
    } else {
        status = ST_ARMED;
        push_event(EV_ARMED, 0);
    }
    hal_irq_restore(s);
}

static int32_t tick_value(uint32_t tick) { return tick < 0x80000000u ? (int32_t)tick : -1; }

static void on_valves(uint32_t tick, uint8_t bits)
{
    bits &= VALVE_MASK;
    uint8_t s = hal_irq_save();
    refill_locked(); /* the queue now holds only ticks after the next one */
    if (status & ST_SAFE) {
        hal_irq_restore(s);
        counters.ignored++;
        return;
    }
    int32_t ahead = (int32_t)(tick - cur_tick);
    if (ahead <= 0) {
        push_event(EV_LATE, tick_value(tick));
        hal_irq_restore(s);
        counters.late++;
        return;
    }
    if (ahead == 1 && next_from_cmd) { /* replaces the command for the next tick */
        dev_next_bits = bits;
        hal_irq_restore(s);
        return;
    }
    uint8_t depth = (uint8_t)(q_n + next_from_cmd);
    uint8_t k = 0;
    while (k < q_n && (int32_t)(queue[k].tick - tick) < 0)
        k++;
    if (k < q_n && queue[k].tick == tick) { /* replaces a queued command */
        queue[k].bits = bits;
    } else if (depth >= QUEUE_DEPTH) {
        push_event(EV_QUEUE_FULL, tick_value(tick));
    } else if (ahead == 1) {
        dev_next_bits = bits;
        next_from_cmd = 1;
    } else {
        memmove(queue + k + 1, queue + k, (size_t)(q_n - k) * sizeof queue[0]);
        queue[k].tick = tick;
        queue[k].bits = bits;
        q_n++;
    }
    hal_irq_restore(s);
}

static uint8_t payload_len(uint8_t type, uint8_t *known)
{
    *known = 1;
    switch (type) {
    case MSG_HELLO:
        return LEN_HELLO;
    case MSG_VALVES:
        return LEN_VALVES;
    case MSG_PING:
        return LEN_PING;
    case MSG_HEARTBEAT:
    case MSG_ESTOP:
    case MSG_ARM:
    case MSG_COUNTERS_REQ:
        return 0;
    default:
        *known = 0;
        return 0;
    }
}

static void handle_frame(const uint8_t *wire, uint16_t n)
{
    static uint8_t raw[MAX_WIRE];
    int size = cobs_decode(wire, n, raw);
    if (size < (int)PROTO_OVERHEAD) {
        counters.malformed++;
        return;
    }
    uint16_t body = (uint16_t)(size - 4);
    if (crc32(raw, body) != get_u32(raw + body)) {
        counters.crc++;
        return;
    }
    uint8_t type = raw[1], known;
    uint16_t seq = get_u16(raw + 2), len = get_u16(raw + 4);
    uint8_t want = payload_len(type, &known);
    if (raw[0] != PROTO_VERSION || !known || len != body - PROTO_HEADER || len != want) {
        counters.malformed++;
        return;
    }
    if (type != MSG_HELLO) {
        uint16_t d = (uint16_t)(seq - rx_expected);
        if (d >= PROTO_SEQ_HALF) {
            counters.out_of_order++;
            return;
        }
        counters.lost += d;
    }
    rx_expected = (uint16_t)(seq + 1);
    last_rx_us = hal_micros();
    const uint8_t *p = raw + PROTO_HEADER;
    switch (type) {
    case MSG_HELLO:
        on_hello(p);
        break;
    case MSG_VALVES:
        on_valves(get_u32(p), p[4]);
        break;
    case MSG_ESTOP:
        enter_safe(ST_ESTOP, EV_ESTOP, 0);
        break;
    case MSG_ARM:
        on_arm();
        break;
    case MSG_PING: {
        uint8_t *q = payload_start();
        memmove(q, p, 4); /* the nonce, before q is written */
        put_u32(q + 4, hal_micros());
        send(MSG_PONG, 8);
        break;
    }
    case MSG_COUNTERS_REQ:
        send_counters();
        break;
    default: /* HEARTBEAT: the watchdog is fed above */
        break;
    }
}

void dev_rx_byte(uint8_t b)
{
    if (b != 0) {
        if (rx_n < MAX_WIRE)
            rx_wire[rx_n++] = b;
        else
            rx_overflow = 1;
        return;
    }
    if (rx_overflow)
        counters.malformed++;
    else if (rx_n)
        handle_frame(rx_wire, rx_n);
    rx_n = 0;
    rx_overflow = 0;
    flush_events();
}

void dev_poll(void)
{
    uint8_t s = hal_irq_save();
    tick_buf_t *done = done_pending ? done_buf : 0;
    done_pending = 0;
    hal_irq_restore(s);
    if (done)
        send_samples(done); /* the interrupt writes the other buffer until the next boundary */
    refill();
    if (!(status & ST_SAFE) && (uint32_t)(hal_micros() - last_rx_us) >= (uint32_t)cfg.watchdog_ms * 1000u)
        enter_safe(ST_WATCHDOG, EV_WATCHDOG, (int32_t)(hal_micros() - last_rx_us));
    flush_events();
}

void dev_init(void)
{
    uint8_t s = hal_irq_save();
    cfg = defaults;
    memset(&counters, 0, sizeof counters);
    trip_counts = counts_at_most(CH_ACTUATOR, cfg.p_trip_Pa);
    status = 0;
    last_actuator = 0;
    ev_head = ev_n = 0;
    q_n = 0;
    rx_expected = tx_seq = 0;
    rx_n = 0;
    rx_overflow = 0;
    done_pending = 0;
    cur_buf = &bufs[0];
    done_buf = &bufs[1];
    start_tick_locked(0, hal_micros());
    enter_safe_locked(0, EV_POWER_UP, 0);
    last_rx_us = hal_micros();
    hal_timer_start(cfg.tick_us, cfg.samples_per_tick);
    hal_irq_restore(s);
}

const dev_counters_t *dev_counters(void) { return &counters; }
const dev_config_t *dev_config(void) { return &cfg; }
uint8_t dev_status(void) { return status; }
uint32_t dev_tick(void) { return cur_tick; }
uint8_t dev_queue_depth(void) { return (uint8_t)(q_n + next_from_cmd); }
