/* The device core: receiver, message handling, the valve command queue, the tick scheduler and the safety
 * (watchdog, overpressure trip, emergency stop, safe state at power-up). Board-independent; see hal.h. */
#ifndef FW_DEVICE_H
#define FW_DEVICE_H
#include <stdint.h>

#define FW_VERSION "hea-fw 1.0.0"
#define QUEUE_DEPTH 16u
#define N_CHANNELS 3u

typedef struct {
    uint32_t crc, malformed, lost, out_of_order, late, ignored, overruns;
} dev_counters_t;

typedef struct {
    uint16_t tick_us;
    uint16_t watchdog_ms;
    uint32_t p_trip_Pa;
    uint8_t safe_bits;
    uint8_t samples_per_tick;
} dev_config_t;

/* Valve bits for the next tick boundary: the board writes them to the pins first thing in its tick
 * interrupt, then calls dev_tick_isr(). */
extern volatile uint8_t dev_next_bits;

/* Power-up: the safe state, the default configuration, EVENT 7 queued. The board has driven the valve pins
 * to the default safe bits before (at reset, before anything else). Starts the tick timer. */
void dev_init(void);

/* Main loop: one received byte; a 0x00 ends a frame, which is checked and handled. */
void dev_rx_byte(uint8_t b);

/* Main loop: sends the finished tick's SAMPLES and pending EVENTs, moves the next tick's command from the
 * queue, and runs the watchdog. */
void dev_poll(void);

/* Tick interrupt: the boundary scheduled at boundary_us has been passed and dev_next_bits is on the pins. */
void dev_tick_isr(uint32_t boundary_us);

/* ADC interrupt: one row of the three channels (raw counts) is complete. */
void dev_sample_isr(const uint16_t counts[N_CHANNELS]);

/* For the tests and the board: the state as the host would see it. */
const dev_counters_t *dev_counters(void);
const dev_config_t *dev_config(void);
uint8_t dev_status(void);
uint32_t dev_tick(void);
uint8_t dev_queue_depth(void);

#endif
