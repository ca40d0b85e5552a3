/* The hardware layer for the Arduino Mega 2560 (ATmega2560, 16 MHz). Pins (firmware/README.md,
 * docs/rig/wiring.md):
 *   D22 (PA0)  HP valve driver gate (high: coil on)
 *   D23 (PA1)  LP valve driver gate (high: coil on)
 *   D11 (PB5)  OC1A, toggled by the timer hardware at every tick boundary: the reference for edge timing
 *   A0 / A1 / A2  supply pressure, actuator pressure, load cell (AVcc = 5 V reference)
 *   D0 / D1    UART0 through the board's USB bridge, 1 000 000 baud 8N1
 *
 * Timer 1 in CTC mode at 2 MHz (prescaler 8) makes the tick: its compare-A interrupt writes the valve bits
 * first, then runs the core; timer 3 starts the sample rows within the tick. A row is three
 * conversions chained by the ADC interrupt at a 500 kHz ADC clock (26 us each). The hardware watchdog
 * resets the board (and so enters the safe state) if the main loop stops. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <stdint.h>

#include "device.h"
#include "hal.h"
#include "proto.h"

#define VALVE_PORT PORTA
#define VALVE_DDR DDRA
#define PIN_HP _BV(PA0)
#define PIN_LP _BV(PA1)
#define PINS (PIN_HP | PIN_LP)
/* A normally-open LP valve (it vents with the coil off, also while the board is in reset): set to 1 and the
 * LP pin is driven inverted, so bit1 keeps meaning "LP open". */
#ifndef LP_NORMALLY_OPEN
#define LP_NORMALLY_OPEN 0
#endif

/* The hardware watchdog resets a stuck main loop into the safe state. Some old Mega 2560 bootloaders do not
 * clear it after such a reset and hang: build those boards with HW_WATCHDOG=0 (firmware/README.md). */
#ifndef HW_WATCHDOG
#define HW_WATCHDOG 1
#endif

#define BAUD_UBRR 1 /* 16 MHz / (8 * (1 + 1)) = 1 Mbaud exactly, with U2X */
#define RX_SIZE 256u
#define TX_SIZE 512u

static inline uint8_t pin_bits(uint8_t bits)
{
    uint8_t p = (uint8_t)(((bits & VALVE_HP) ? PIN_HP : 0) | ((bits & VALVE_LP) ? PIN_LP : 0));
    return LP_NORMALLY_OPEN ? (uint8_t)(p ^ PIN_LP) : p;
}

/* Before .data and .bss are set up, before main: the valve pins to the default safe state (HP closed, LP
 * open), and the watchdog off in case it caused this reset. */
void early_safe(void) __attribute__((naked, used, section(".init3")));
void early_safe(void)
{
    MCUSR = 0;
    wdt_disable();
    VALVE_PORT = (uint8_t)((VALVE_PORT & ~PINS) | pin_bits(VALVE_LP));
    VALVE_DDR |= PINS;
}

void hal_set_valves(uint8_t bits)
{
    uint8_t s = SREG;
    cli();
    VALVE_PORT = (uint8_t)((VALVE_PORT & ~PINS) | pin_bits(bits));
    SREG = s;
}

uint8_t hal_irq_save(void)
{
    uint8_t s = SREG;
    cli();
    return s;
}

void hal_irq_restore(uint8_t saved) { SREG = saved; }

/* ---- clock and tick ------------------------------------------------------------------------------------ */

static volatile uint32_t base_us; /* device time at the last tick boundary */
static volatile uint16_t tick_us;
static volatile uint8_t spt, row;

uint32_t hal_micros(void)
{
    uint8_t s = SREG;
    cli();
    uint16_t t = TCNT1;
    uint32_t b = base_us;
    if ((TIFR1 & _BV(OCF1A)) && t < OCR1A / 2) /* wrapped, interrupt not yet run */
        b += tick_us;
    SREG = s;
    return b + t / 2u;
}

static volatile uint8_t adc_ch, adc_busy;
static uint16_t adc_row[N_CHANNELS];

static void adc_start_row(void)
{
    if (adc_busy) /* the last row is still converting: this one is skipped (the tick has fewer rows) */
        return;
    adc_busy = 1;
    adc_ch = 0;
    ADMUX = _BV(REFS0);
    ADCSRA |= _BV(ADSC);
}

ISR(ADC_vect)
{
    adc_row[adc_ch] = ADC;
    if (++adc_ch < N_CHANNELS) {
        ADMUX = (uint8_t)(_BV(REFS0) | adc_ch);
        ADCSRA |= _BV(ADSC);
    } else {
        adc_busy = 0;
        dev_sample_isr(adc_row);
    }
}

/* The tick: timer 1 runs undisturbed (its compare register is written only at a start), so the boundaries
 * are exact multiples of the tick. Timer 3 paces the rows within the tick and is put back to zero at each
 * boundary, so a row period rounded to the timer's 0.5 us cannot drift against the tick. */
ISR(TIMER1_COMPA_vect)
{
    VALVE_PORT = (uint8_t)((VALVE_PORT & ~PINS) | pin_bits(dev_next_bits)); /* the edge, first */
    TCNT3 = 0;
    TIFR3 = _BV(OCF3A);
    row = 1;
    uint32_t b = base_us + tick_us;
    base_us = b;
    adc_start_row();
    dev_tick_isr(b);
}

ISR(TIMER3_COMPA_vect)
{
    if (row < spt) {
        row++;
        adc_start_row();
    }
}

void hal_timer_start(uint16_t tick, uint8_t samples_per_tick)
{
    uint8_t s = SREG;
    cli();
    base_us = hal_micros();
    tick_us = tick;
    spt = samples_per_tick;
    row = 1;
    TCCR1B = 0;
    TCCR3B = 0;
    TCNT1 = 0;
    TCNT3 = 0;
    OCR1A = (uint16_t)(2u * tick - 1u);
    OCR3A = (uint16_t)(2u * tick / samples_per_tick - 1u);
    TIFR1 = _BV(OCF1A);
    TIFR3 = _BV(OCF3A);
    TIMSK1 = _BV(OCIE1A);
    TIMSK3 = samples_per_tick > 1 ? _BV(OCIE3A) : 0;
    TCCR1A = _BV(COM1A0); /* OC1A toggles at each boundary */
    TCCR3A = 0;
    TCCR1B = _BV(WGM12) | _BV(CS11); /* CTC, clk/8 */
    if (samples_per_tick > 1)
        TCCR3B = _BV(WGM32) | _BV(CS31);
    adc_start_row();
    SREG = s;
}

uint16_t hal_min_sample_period_us(void) { return 100; } /* 3 x 26 us conversions and the interrupts */

/* ---- UART0 --------------------------------------------------------------------------------------------- */

static uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static uint8_t tx_buf[TX_SIZE];
static volatile uint16_t tx_head, tx_tail;

ISR(USART0_RX_vect)
{
    uint8_t b = UDR0;
    uint8_t next = (uint8_t)(rx_head + 1u);
    if (next != rx_tail) { /* a full ring drops the byte: the frame fails its CRC and is counted */
        rx_buf[rx_head] = b;
        rx_head = next;
    }
}

ISR(USART0_UDRE_vect)
{
    if (tx_tail == tx_head) {
        UCSR0B &= (uint8_t)~_BV(UDRIE0);
        return;
    }
    UDR0 = tx_buf[tx_tail];
    tx_tail = (uint16_t)((tx_tail + 1u) % TX_SIZE);
}

uint16_t hal_tx_space(void)
{
    uint8_t s = SREG;
    cli();
    uint16_t used = (uint16_t)((tx_head + TX_SIZE - tx_tail) % TX_SIZE);
    SREG = s;
    return (uint16_t)(TX_SIZE - 1u - used);
}

void hal_tx_write(const uint8_t *p, uint16_t n)
{
    uint16_t h = tx_head;
    for (uint16_t i = 0; i < n; i++) {
        tx_buf[h] = p[i];
        h = (uint16_t)((h + 1u) % TX_SIZE);
    }
    uint8_t s = SREG;
    cli();
    tx_head = h;
    UCSR0B |= _BV(UDRIE0);
    SREG = s;
}

static int rx_get(void)
{
    if (rx_tail == rx_head)
        return -1;
    uint8_t b = rx_buf[rx_tail];
    rx_tail = (uint8_t)(rx_tail + 1u);
    return b;
}

int main(void)
{
    UCSR0A = _BV(U2X0); /* before the rate: simavr derives the baud rate when UBRR is written */
    UBRR0 = BAUD_UBRR;
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
    DDRB |= _BV(PB5);
    DIDR0 = 0x07;                                                   /* A0-A2: analog only */
    ADCSRA = _BV(ADEN) | _BV(ADIE) | _BV(ADPS2) | _BV(ADPS0);      /* 16 MHz / 32 = 500 kHz */
    dev_init();
    if (HW_WATCHDOG)
        wdt_enable(WDTO_60MS);
    sei();
    for (;;) {
        int b;
        while ((b = rx_get()) >= 0)
            dev_rx_byte((uint8_t)b);
        dev_poll();
        if (HW_WATCHDOG)
            wdt_reset();
    }
}
