/* The hardware layer: what the device core (device.c) needs from a board. hal_avr.c implements it for the
 * Arduino Mega 2560, hal_host.c on a PC with a simulated clock for the tests.
 *
 * Contexts: the board calls dev_tick_isr() at every tick boundary and dev_sample_isr() for every completed
 * sample row, both from interrupts; dev_rx_byte() and dev_poll() from its main loop. The core calls the
 * functions below from either context. */
#ifndef FW_HAL_H
#define FW_HAL_H
#include <stdint.h>

/* Drives the valve outputs now (bit0 HP, bit1 LP; a set bit energises the coil). */
void hal_set_valves(uint8_t bits);

/* Device microseconds, wrapping at 2^32. */
uint32_t hal_micros(void);

/* Interrupts off / restored around the few statements that the tick interrupt must see as one. */
uint8_t hal_irq_save(void);
void hal_irq_restore(uint8_t saved);

/* Transmit queue: free bytes, and append (the core writes a frame only when it fits, whole). */
uint16_t hal_tx_space(void);
void hal_tx_write(const uint8_t *p, uint16_t n);

/* (Re)starts the tick timer: a tick boundary now (tick 0 begins, whose first sample row is taken now), then
 * every tick_us, with samples_per_tick rows of the three channels evenly spaced within each tick. */
void hal_timer_start(uint16_t tick_us, uint8_t samples_per_tick);

/* The shortest time between sample rows the board's ADC can keep (three conversions), microseconds. */
uint16_t hal_min_sample_period_us(void);

#endif
