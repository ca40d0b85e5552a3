/* Consistent Overhead Byte Stuffing (Cheshire & Baker, IEEE/ACM Trans. Networking 7(2), 1999): the frame
 * contains no 0x00, so 0x00 delimits frames on the byte stream. Same encoding as Python's cobs.cobs. */
#ifndef FW_COBS_H
#define FW_COBS_H
#include <stdint.h>
#include <stddef.h>

/* the longest encoding of n bytes (one code byte per 254 data bytes, plus one), without the delimiter */
#define COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)

/* Encodes n bytes of src into dst (room for COBS_MAX_ENCODED(n)); returns the encoded length. */
size_t cobs_encode(const uint8_t *src, size_t n, uint8_t *dst);

/* Decodes n encoded bytes (no delimiter) into dst (room for n bytes); returns the decoded length, or -1 when
 * the input is not a valid encoding (a 0x00 inside, or a code byte pointing past the end). */
int cobs_decode(const uint8_t *src, size_t n, uint8_t *dst);

#endif
