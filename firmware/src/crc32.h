/* CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected = 0xEDB88320, init and xorout 0xFFFFFFFF): the same value as
 * zlib's crc32(), which the host side uses. */
#ifndef FW_CRC32_H
#define FW_CRC32_H
#include <stdint.h>
#include <stddef.h>

uint32_t crc32_update(uint32_t crc, const uint8_t *p, size_t n); /* crc of the bytes so far (start at 0) */

static inline uint32_t crc32(const uint8_t *p, size_t n) { return crc32_update(0, p, n); }

#endif
