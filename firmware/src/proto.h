/* Rig device protocol, version 1 (docs/rig/protocol.md): frame layout, message types and codes.
 * Decoded frame, little-endian: ver u8 | type u8 | seq u16 | len u16 | payload[len] | crc u32. */
#ifndef FW_PROTO_H
#define FW_PROTO_H
#include <stdint.h>

#define PROTO_VERSION 1u
#define PROTO_HEADER 6u
#define PROTO_OVERHEAD 10u /* header and CRC: the smallest frame */
#define PROTO_MAX_PAYLOAD 240u
#define PROTO_MAX_FRAME (PROTO_OVERHEAD + PROTO_MAX_PAYLOAD)
#define PROTO_SEQ_HALF 32768u

/* host -> device */
enum {
    MSG_HELLO = 0x01,
    MSG_HEARTBEAT = 0x02,
    MSG_VALVES = 0x03,
    MSG_ESTOP = 0x04,
    MSG_ARM = 0x05,
    MSG_PING = 0x06,
    MSG_COUNTERS_REQ = 0x07,
};

/* device -> host */
enum {
    MSG_HELLO_ACK = 0x81,
    MSG_SAMPLES = 0x82,
    MSG_EVENT = 0x83,
    MSG_PONG = 0x84,
    MSG_COUNTERS = 0x85,
};

/* EVENT codes */
enum {
    EV_WATCHDOG = 1,
    EV_OVERPRESSURE = 2,
    EV_ESTOP = 3,
    EV_LATE = 4,
    EV_QUEUE_FULL = 5,
    EV_ARMED = 6,
    EV_POWER_UP = 7,
    EV_ARM_REFUSED = 8,
};

/* SAMPLES.status bits */
#define ST_SAFE 0x01u
#define ST_ARMED 0x02u
#define ST_OVERPRESSURE 0x04u
#define ST_WATCHDOG 0x08u
#define ST_ESTOP 0x10u

/* valve bits */
#define VALVE_HP 0x01u
#define VALVE_LP 0x02u
#define VALVE_MASK 0x03u

/* payload sizes of the host's messages (a frame whose len differs is malformed) */
#define LEN_HELLO 10u
#define LEN_VALVES 5u
#define LEN_PING 4u

/* SAMPLES: 13 bytes of header and 6 a sample row, within the 240-byte payload */
#define SAMPLES_HEAD 13u
#define MAX_SAMPLES_PER_TICK ((PROTO_MAX_PAYLOAD - SAMPLES_HEAD) / 6u) /* 37 */

static inline uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }
static inline uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline uint8_t *put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    return p + 2;
}
static inline uint8_t *put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
    return p + 4;
}

#endif
